// The trusted face-record decoders of formats/include/tsfsl/formats/FaceRecord.hpp and the cycle
// step of FaceCycle.hpp, copied line by line to GLSL (spec formats/tsfsl-format.md, "The TSFSL
// array" and "Geometry records"; paper §3.3, §4.3.2): the ray caster walks the same words on the
// GPU as render/ does on the CPU. tests/test_glsl_face_record.cpp runs every function here on the
// same words as its C++ original and compares the results; a change to one side without the other
// fails there. The constants (kLinkMask, ...) come from FaceRecordConstants.glsl, which is
// generated from FaceRecord.hpp (viewer/src/GenerateGlslConstants.cpp), never retyped.
//
// The words: one SSBO at binding TSFSL_WORDS_BINDING holds the arrays of all bricks back to back.
// Where the C++ takes the brick's array `const std::uint32_t* w`, these take `uint base`, the
// brick's first word in that buffer, and read w[i] as tsfslWords[base + i]: every address (face,
// link, stream) stays brick-local, as the links in the words are.
//
// Trusted, as the C++: the brick must have passed validateBrick (readTsfsl does that), else these
// read out of bounds.

layout(std430, binding = TSFSL_WORDS_BINDING) readonly buffer TsfslWords {
    uint tsfslWords[];
};

// ---- header and terminator --------------------------------------------------------------------
uint linkOf(uint word) {
    return word & kLinkMask;
}
bool flagOf(uint word) {
    return (word & kFlagBit) != 0u;
}
bool isLast(uint header) {
    return (header & kLastBit) != 0u;
}
uint shapeOf(uint header) {
    return header >> kShapeShift;
}
// A back link that names no face: the cell behind is outside the mesh or in another brick.
bool isOutside(uint link) {
    return link == kLinkOutsideMesh || link == kLinkOutsideBrick;
}

// ---- record shapes and sizes ------------------------------------------------------------------
// Fans and triangulated faces store r2 and start their stream with the centroid c.
bool hasCentroid(uint shape) {
    return shape != 3u && shape != 4u;
}
// Long fans and triangulated faces store their counts in the word after the header.
bool hasCountWord(uint shape) {
    return shape == kShapeLongFan || shape == kShapeTriangulated;
}
// The words between the header and the index stream: count word, r2.
uint wordsBeforeStream(uint shape) {
    return (hasCountWord(shape) ? 1u : 0u) + (hasCentroid(shape) ? 1u : 0u);
}
// The stream's length: centroid, polygon, triangle corners.
uint indexCount(uint shape, uint nPolygon, uint nTriangles) {
    return (hasCentroid(shape) ? 1u : 0u) + nPolygon + 3u * nTriangles;
}
uint streamWords(uint nIndices, bool bits16) {
    return bits16 ? (nIndices + 1u) / 2u : nIndices;
}

// Where the parts of one face's record lie (brick-local word addresses).
struct FaceRecord {
    uint shape;
    uint nPolygon;   // polygon vertices
    uint nTriangles; // explicit triangles (kShapeTriangulated), else 0
    uint r2Word;     // address of r2 (hasCentroid(shape))
    uint stream;     // address of the index stream's first word
    uint nIndices;   // stream length: centroid + polygon + 3 * triangles
    uint end;        // the word after the record: the next header, or the terminator
};

// The record of the face at `face` with this shape and these counts (nothing is read).
FaceRecord recordLayout(uint face, uint shape, uint nPolygon, uint nTriangles, bool bits16) {
    FaceRecord r;
    r.shape = shape;
    r.nPolygon = nPolygon;
    r.nTriangles = nTriangles;
    r.stream = face + 1u + wordsBeforeStream(shape);
    r.r2Word = r.stream - 1u; // r2 is the word before the stream
    r.nIndices = indexCount(shape, nPolygon, nTriangles);
    r.end = r.stream + streamWords(r.nIndices, bits16);
    return r;
}

// ---- decoding, trusted (a validated brick) ----------------------------------------------------
FaceRecord decodeRecord(uint base, uint face, bool bits16) {
    uint shape = shapeOf(tsfslWords[base + face]);
    switch (shape) {
    case 3u:
        return recordLayout(face, 3u, 3u, 0u, bits16);
    case 4u:
        return recordLayout(face, 4u, 4u, 0u, bits16);
    case kShapeLongFan:
        return recordLayout(face, kShapeLongFan, tsfslWords[base + face + 1u], 0u, bits16);
    case kShapeTriangulated:
        return recordLayout(face, kShapeTriangulated, tsfslWords[base + face + 1u] & kCountMask,
                            tsfslWords[base + face + 1u] >> kTriangleCountShift, bits16);
    default: // short fan (a validated brick has no shape 1 or 2): the shape is the count
        return recordLayout(face, shape, shape, 0u, bits16);
    }
}
uint recordEnd(uint base, uint face, bool bits16) {
    return decodeRecord(base, face, bits16).end;
}
// Index i of a stream.
uint recordIndex(uint base, uint stream, uint i, bool bits16) {
    return bits16 ? (tsfslWords[base + stream + i / 2u] >> ((i & 1u) * 16u)) & 0xFFFFu
                  : tsfslWords[base + stream + i];
}
// The word that holds index i of a stream.
uint recordIndexWord(uint stream, uint i, bool bits16) {
    return stream + (bits16 ? i / 2u : i);
}
// The cell word of the sequence that the face at `last` (marked last) ends: after the terminator.
uint sequenceCell(uint base, uint last, bool bits16) {
    return tsfslWords[base + recordEnd(base, last, bits16) + 1u];
}
// The next face header in array order: the next record, or after a last face's terminator and
// cell word the next sequence's first face.
uint nextHeader(uint base, uint face, bool bits16) {
    return recordEnd(base, face, bits16) + (isLast(tsfslWords[base + face]) ? 2u : 0u);
}

// ---- the face cycle (FaceCycle.hpp; spec "Faces, sides and cycles"; paper §3.2.1, Fig. 6) -----
// One side of a face: the face's header address, and whether the cell meant is the one in front
// of the face (whose sequence holds it) or the one behind.
struct FaceSide {
    uint face;
    bool cellInFront;
};

// The next face of the same cell: in front of a face, the next face of its sequence (stored right
// after its record) or, after the last face, the terminator's link and flag; behind a face, its
// back link and flag. Behind a face whose back link is outside (no cell there), the result's face
// is that outside value, which is no face (callers that may get there check isOutside first).
void stepOnCycle(uint base, inout uint face, inout bool cellInFront, bool bits16) {
    uint link = face; // behind a face: its header holds the back link and flag
    if (cellInFront) {
        uint end = recordEnd(base, face, bits16);
        if (!isLast(tsfslWords[base + face])) {
            face = end;
            return;
        }
        link = end; // the terminator
    }
    face = linkOf(tsfslWords[base + link]);
    cellInFront = flagOf(tsfslWords[base + link]);
}
// The same step on a FaceSide.
FaceSide nextOnCycle(uint base, FaceSide s, bool bits16) {
    stepOnCycle(base, s.face, s.cellInFront, bits16);
    return s;
}
