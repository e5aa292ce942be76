// The GLSL face-record decoder (viewer/shaders/FaceRecord.glsl) against its C++ original
// (formats/include/tsfsl/formats/FaceRecord.hpp, FaceCycle.hpp) on the same words, on the GPU:
// random bricks of every record shape (triangles, quads, short fans 5..62, long fans of 63 up to
// hundreds of vertices, triangulated faces), 16- and 32-bit indices, random back links (outside
// values included), flags, sequences with their terminators and cell words, placed in one SSBO at
// several brick base offsets (the viewer keeps all bricks in one buffer). The decode kernel
// (DecodeFaceRecords.comp) writes every decoder's result per face; each is compared with the C++
// decoder's. Mutants of the generated constants and of the GLSL prove that the comparison sees a
// one-constant or one-operator slip.
//
// The context is created in main: without one (no display, no OpenGL 4.3 core) the program fails
// with exit code 2 and one line (tools/common/ExitCodes.hpp), never skips; the ctest
// viewer.no-display checks that line.
#include "ExitCodes.hpp"
#include "support/GlslTestSupport.hpp"
#include "tsfsl/formats/FaceCycle.hpp"
#include "tsfsl/formats/FaceRecord.hpp"
#include "tsfsl/viewer/DecodeFaceRecords.hpp"
#include "tsfsl/viewer/GlContext.hpp"
#include "tsfsl/viewer/GlError.hpp"
#include "tsfsl/viewer/ShaderProgram.hpp"
#include "tsfsl/viewer/Shaders.hpp"
#include "tsfsl/viewer/StorageBuffer.hpp"

#include <array>
#include <bit>
#include <cstdint>
#include <gtest/gtest.h>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace tsfsl::format;
namespace viewer = tsfsl::viewer;
namespace decode = tsfsl::viewer::decode;

namespace {

// ---- random bricks --------------------------------------------------------------------------
struct FaceSpec {
    std::uint32_t shape = 3, nPolygon = 3, nTriangles = 0;
    std::uint32_t address = 0;
    bool last = false;
};

struct RandomBrick {
    std::vector<std::uint32_t> words;
    std::vector<FaceSpec> faces;
    bool bits16 = false;
    std::size_t sequences = 0;
};

// A face of a random shape: mostly triangles and quads, as in CFD meshes, but every shape often
// enough that each brick has many of each.
FaceSpec randomFace(std::mt19937& rng) {
    const auto pick = [&](std::uint32_t lo, std::uint32_t hi) {
        return std::uniform_int_distribution<std::uint32_t>(lo, hi)(rng);
    };
    const std::uint32_t kind = pick(0, 9);
    if (kind <= 2) return {3, 3, 0};
    if (kind <= 4) return {4, 4, 0};
    if (kind <= 6) {
        const std::uint32_t n = pick(5, kMaxShortFan);
        return {fanShape(n), n, 0};
    }
    if (kind == 7) { // long fans, some of hundreds of vertices
        const std::uint32_t n = pick(0, 3) == 0 ? pick(200, 900) : pick(kMaxShortFan + 1, 100);
        return {fanShape(n), n, 0};
    }
    const std::uint32_t n = pick(0, 4) == 0 ? pick(100, 400) : pick(3, 30); // triangulated
    return {kShapeTriangulated, n, pick(1, 2 * n)};
}

// The shapes at their limits, at the start of every brick: the smallest and largest short fans,
// the smallest long fan, one of hundreds of vertices, triangulated faces with t = 1, large t and
// n >= 2^15.
std::vector<FaceSpec> edgeFaces() {
    return {{5, 5, 0},
            {kMaxShortFan, kMaxShortFan, 0},
            {kShapeLongFan, kMaxShortFan + 1, 0},
            {kShapeLongFan, 777, 0},
            {kShapeTriangulated, 3, 1},
            {kShapeTriangulated, 4, 2},
            {kShapeTriangulated, 300, 298},
            {kShapeTriangulated, 0x8000 + 5, 2}}; // n's top bit (kCountMask)
}

// A brick of `nSequences` sequences of 1..8 random faces, laid out as the spec's "Layout": each
// sequence's records back to back, the last face marked, then the terminator and the cell word
// (the sequence's index). Back links name random faces of the brick or are outside values (flag
// clear then, as the spec says); terminators link random faces.
RandomBrick randomBrick(std::mt19937& rng, bool bits16, std::size_t nSequences) {
    RandomBrick b;
    b.bits16 = bits16;
    b.sequences = nSequences;
    std::vector<FaceSpec> pending = edgeFaces();
    std::uint32_t address = 0;
    for (std::size_t s = 0; s < nSequences; ++s) {
        const std::size_t n = std::uniform_int_distribution<std::size_t>(1, 8)(rng);
        for (std::size_t i = 0; i < n; ++i) {
            FaceSpec f = pending.empty() ? randomFace(rng) : pending.back();
            if (!pending.empty()) pending.pop_back();
            f.address = address;
            f.last = i + 1 == n;
            address += recordWords(f.shape, f.nPolygon, f.nTriangles, bits16) + (f.last ? 2 : 0);
            b.faces.push_back(f);
        }
    }
    b.words.assign(address, 0);

    const auto anyFace = [&] {
        return b.faces[std::uniform_int_distribution<std::size_t>(0, b.faces.size() - 1)(rng)]
            .address;
    };
    const auto coin = [&] { return std::uniform_int_distribution<int>(0, 1)(rng) == 1; };
    const std::uint32_t top = bits16 ? 0xFFFEu : 0xFFFFFFFFu; // (0xFFFF: the 16-bit pad)
    std::uniform_int_distribution<std::uint32_t> index(0, top);
    std::uint32_t cell = 0;
    std::vector<std::uint32_t> indices;
    for (const FaceSpec& f : b.faces) {
        const int linkKind = std::uniform_int_distribution<int>(0, 9)(rng);
        const std::uint32_t link = linkKind == 0   ? kLinkOutsideMesh
                                   : linkKind == 1 ? kLinkOutsideBrick
                                                   : anyFace();
        const bool flag = !isOutside(link) && coin();
        indices.resize(indexCount(f.shape, f.nPolygon, f.nTriangles));
        for (auto& i : indices)
            i = index(rng);
        if (coin()) indices.back() = top; // the largest index beside the padding
        const auto r2 =
            std::bit_cast<std::uint32_t>(std::uniform_real_distribution<float>(0, 9)(rng));
        const std::uint32_t end =
            encodeRecord(b.words.data(), f.address, makeHeader(link, flag, f.last, f.shape),
                         f.nPolygon, f.nTriangles, r2, indices.data(), bits16);
        if (f.last) {
            b.words[end] = makeTerminator(anyFace(), coin());
            b.words[end + 1] = cell++;
        }
    }
    return b;
}

// ---- the expected results: the C++ decoders -------------------------------------------------
using Fields = std::array<std::uint32_t, decode::kFieldCount>;

Fields expectedFields(const std::uint32_t* w, std::uint32_t face, bool bits16) {
    Fields f{};
    const std::uint32_t header = w[face];
    const FaceRecord r = decodeRecord(w, face, bits16);
    f[decode::kFieldShape] = r.shape;
    f[decode::kFieldNPolygon] = r.nPolygon;
    f[decode::kFieldNTriangles] = r.nTriangles;
    f[decode::kFieldR2Word] = r.r2Word;
    f[decode::kFieldStream] = r.stream;
    f[decode::kFieldNIndices] = r.nIndices;
    f[decode::kFieldEnd] = r.end;
    f[decode::kFieldRecordEnd] = recordEnd(w, face, bits16);
    f[decode::kFieldHeaderShape] = shapeOf(header);
    f[decode::kFieldLink] = linkOf(header);
    f[decode::kFieldFlag] = flagOf(header);
    f[decode::kFieldLast] = isLast(header);
    f[decode::kFieldOutside] = isOutside(linkOf(header));
    f[decode::kFieldHasCentroid] = hasCentroid(r.shape);
    f[decode::kFieldHasCountWord] = hasCountWord(r.shape);
    f[decode::kFieldWordsBeforeStream] = wordsBeforeStream(r.shape);
    f[decode::kFieldIndexCount] = indexCount(r.shape, r.nPolygon, r.nTriangles);
    f[decode::kFieldStreamWords] = streamWords(r.nIndices, bits16);
    f[decode::kFieldNextHeader] = nextHeader(w, face, bits16);
    f[decode::kFieldSequenceCell] =
        isLast(header) ? sequenceCell(w, face, bits16) : decode::kNotLast;
    std::uint32_t stepFace = face;
    bool stepInFront = true;
    stepOnCycle(w, stepFace, stepInFront, bits16);
    f[decode::kFieldFrontStepFace] = stepFace;
    f[decode::kFieldFrontStepInFront] = stepInFront;
    const FaceSide behind = nextOnCycle(w, FaceSide{face, false}, bits16);
    f[decode::kFieldBackStepFace] = behind.face;
    f[decode::kFieldBackStepInFront] = behind.cellInFront;
    return f;
}

const char* fieldName(std::uint32_t field) {
#define TSFSL_FIELD_NAME(name) #name,
    static constexpr const char* kNames[] = {TSFSL_DECODE_FIELDS(TSFSL_FIELD_NAME)};
#undef TSFSL_FIELD_NAME
    return field < decode::kFieldCount ? kNames[field] : "?";
}

// ---- the GPU run ----------------------------------------------------------------------------
// Where a brick lies in the one words buffer.
struct Placement {
    const RandomBrick* brick;
    std::uint32_t base;
};

struct Jobs {
    std::vector<std::uint32_t> words; // decode::kJobWords per job
    std::vector<const RandomBrick*> brick;
    std::vector<std::uint32_t> indexOut;
    std::uint32_t indexWords = 0;
    [[nodiscard]] std::size_t size() const { return brick.size(); }
};

// The words buffer: the placed bricks, with random words between them (which no decoder may
// read), each brick at its base.
std::vector<std::uint32_t> layOut(std::mt19937& rng, std::vector<Placement>& placements,
                                  const std::vector<std::uint32_t>& gaps) {
    std::vector<std::uint32_t> all;
    for (std::size_t i = 0; i < placements.size(); ++i) {
        for (std::uint32_t g = 0; g < gaps[i]; ++g)
            all.push_back(static_cast<std::uint32_t>(rng()));
        placements[i].base = static_cast<std::uint32_t>(all.size());
        const auto& w = placements[i].brick->words;
        all.insert(all.end(), w.begin(), w.end());
    }
    return all;
}

Jobs makeJobs(const std::vector<Placement>& placements) {
    Jobs jobs;
    for (const Placement& p : placements) {
        for (const FaceSpec& f : p.brick->faces) {
            const std::uint32_t n = indexCount(f.shape, f.nPolygon, f.nTriangles);
            jobs.words.insert(jobs.words.end(), {0, 0, 0, 0, 0});
            std::uint32_t* job = &jobs.words[jobs.words.size() - decode::kJobWords];
            job[decode::kJobBase] = p.base;
            job[decode::kJobFace] = f.address;
            job[decode::kJobBits16] = p.brick->bits16;
            job[decode::kJobIndexOut] = jobs.indexWords;
            job[decode::kJobIndexCapacity] = n;
            jobs.brick.push_back(p.brick);
            jobs.indexOut.push_back(jobs.indexWords);
            jobs.indexWords += 2 * n;
        }
    }
    return jobs;
}

struct GpuResult {
    std::vector<std::uint32_t> fields;
    std::vector<std::uint32_t> indices;
};

GpuResult runKernel(const std::vector<viewer::ShaderSource>& parts,
                    const std::vector<std::uint32_t>& words, const Jobs& jobs) {
    const viewer::ShaderProgram program =
        viewer::ShaderProgram::compute("decode-face-records", parts);
    const viewer::StorageBuffer wordsBuffer(words);
    const viewer::StorageBuffer jobsBuffer(jobs.words);
    const viewer::StorageBuffer fieldsBuffer(jobs.size() * decode::kFieldCount);
    const viewer::StorageBuffer indicesBuffer(jobs.indexWords);
    wordsBuffer.bind(viewer::kWordsBinding);
    jobsBuffer.bind(decode::kDecodeJobsBinding);
    fieldsBuffer.bind(decode::kDecodeFieldsBinding);
    indicesBuffer.bind(decode::kDecodeIndicesBinding);
    program.dispatch(static_cast<std::uint32_t>((jobs.size() + 63) / 64)); // local_size_x = 64
    return {fieldsBuffer.read(), indicesBuffer.read()};
}

// Every field and every index of every job, GPU against C++: the number of differences, the
// first few described in `report`.
std::size_t compare(const Jobs& jobs, const GpuResult& gpu, std::string& report) {
    std::size_t differences = 0;
    std::ostringstream out;
    const auto note = [&](std::size_t job, const std::string& what, std::uint32_t want,
                          std::uint32_t got) {
        if (++differences > 12) return;
        const std::uint32_t* j = &jobs.words[job * decode::kJobWords];
        out << "job " << job << " (base " << j[decode::kJobBase] << ", face " << j[decode::kJobFace]
            << ", " << (j[decode::kJobBits16] ? 16 : 32) << "-bit): " << what << ": C++ " << want
            << ", GLSL " << got << "\n";
    };
    for (std::size_t job = 0; job < jobs.size(); ++job) {
        const std::uint32_t* j = &jobs.words[job * decode::kJobWords];
        const std::uint32_t* w = jobs.brick[job]->words.data();
        const std::uint32_t face = j[decode::kJobFace];
        const bool bits16 = j[decode::kJobBits16] != 0;
        const Fields want = expectedFields(w, face, bits16);
        for (std::uint32_t k = 0; k < decode::kFieldCount; ++k)
            if (gpu.fields[job * decode::kFieldCount + k] != want[k])
                note(job, fieldName(k), want[k], gpu.fields[job * decode::kFieldCount + k]);
        const FaceRecord r = decodeRecord(w, face, bits16);
        for (std::uint32_t i = 0; i < j[decode::kJobIndexCapacity]; ++i) {
            const std::uint32_t at = jobs.indexOut[job] + 2 * i;
            if (gpu.indices[at] != recordIndex(w, r.stream, i, bits16))
                note(job, "recordIndex " + std::to_string(i), recordIndex(w, r.stream, i, bits16),
                     gpu.indices[at]);
            if (gpu.indices[at + 1] != recordIndexWord(r.stream, i, bits16))
                note(job, "recordIndexWord " + std::to_string(i),
                     recordIndexWord(r.stream, i, bits16), gpu.indices[at + 1]);
        }
    }
    report = out.str();
    return differences;
}

std::vector<viewer::ShaderSource> decoderParts() {
    namespace s = viewer::shaders;
    return {s::kFaceRecordConstants, s::kDecodeFaceRecordsLayout, s::kFaceRecord,
            s::kDecodeFaceRecords};
}

// The bricks of every test: a 16-bit and a 32-bit brick, placed at base 0, after a gap, and the
// 16-bit one once more at an odd base, so that every decoder runs at three bases.
class GlslFaceRecord : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        std::mt19937 rng(20240611);
        bricks_ = std::make_unique<std::array<RandomBrick, 2>>();
        (*bricks_)[0] = randomBrick(rng, true, 1200);
        (*bricks_)[1] = randomBrick(rng, false, 1200);
        placements_ = {{&(*bricks_)[0], 0}, {&(*bricks_)[1], 0}, {&(*bricks_)[0], 0}};
        // gaps of 13 and 7 or 8 words: the third base odd
        const std::size_t third = (*bricks_)[0].words.size() + 13 + (*bricks_)[1].words.size() + 7;
        words_ = layOut(rng, placements_, {0, 13, third % 2 == 1 ? 7u : 8u});
        jobs_ = makeJobs(placements_);
    }
    static void TearDownTestSuite() { bricks_.reset(); }

    static std::unique_ptr<std::array<RandomBrick, 2>> bricks_;
    static std::vector<Placement> placements_;
    static std::vector<std::uint32_t> words_;
    static Jobs jobs_;
};
std::unique_ptr<std::array<RandomBrick, 2>> GlslFaceRecord::bricks_;
std::vector<Placement> GlslFaceRecord::placements_;
std::vector<std::uint32_t> GlslFaceRecord::words_;
Jobs GlslFaceRecord::jobs_;

// The test data is what it claims: the C++ decoders walk each brick's faces in array order.
TEST_F(GlslFaceRecord, TheBricksHoldEveryShapeAndSequence) {
    std::array<std::size_t, 64> shapes{};
    std::size_t hundreds = 0, lastFaces = 0, outside = 0, bits16Odd = 0;
    for (const RandomBrick& b : *bricks_) {
        for (std::size_t i = 0; i < b.faces.size(); ++i) {
            const FaceSpec& f = b.faces[i];
            ASSERT_EQ(decodeRecord(b.words.data(), f.address, b.bits16).nPolygon, f.nPolygon);
            const std::uint32_t next = i + 1 < b.faces.size()
                                           ? b.faces[i + 1].address
                                           : static_cast<std::uint32_t>(b.words.size());
            ASSERT_EQ(nextHeader(b.words.data(), f.address, b.bits16), next);
            ++shapes[f.shape];
            hundreds += f.nPolygon >= 200;
            lastFaces += f.last;
            outside += isOutside(linkOf(b.words[f.address]));
            bits16Odd += b.bits16 && indexCount(f.shape, f.nPolygon, f.nTriangles) % 2 == 1;
        }
        EXPECT_LT(b.words.size(), kMaxBrickWords);
    }
    for (std::uint32_t shape : {0u, 3u, 4u, 5u, 6u, 30u, 62u, 63u})
        EXPECT_GT(shapes[shape], 0u) << "shape " << shape;
    EXPECT_GT(shapes[kShapeTriangulated], 200u);
    EXPECT_GT(shapes[kShapeLongFan], 200u);
    EXPECT_GT(hundreds, 50u);
    EXPECT_EQ(lastFaces, (*bricks_)[0].sequences + (*bricks_)[1].sequences);
    EXPECT_GT(outside, 500u);
    EXPECT_GT(bits16Odd, 500u);
    EXPECT_GT(placements_[1].base, 0u);
    EXPECT_EQ(placements_[2].base % 2, 1u); // an odd base: no accidental alignment
    std::cout << "faces: " << (*bricks_)[0].faces.size() << " (16-bit), "
              << (*bricks_)[1].faces.size() << " (32-bit); jobs " << jobs_.size() << ", words "
              << words_.size() << ", stream indices " << jobs_.indexWords / 2 << "\n";
}

TEST_F(GlslFaceRecord, DecodesAsTheCppDecodersOnTheSameWords) {
    const GpuResult gpu = runKernel(decoderParts(), words_, jobs_);
    std::string report;
    EXPECT_EQ(compare(jobs_, gpu, report), 0u) << report;
}

// One slip in a constant or an operator, and the comparison finds it: each mutant is a copy of
// the sources with one text replaced (the replacement must exist, so that a renamed constant does
// not leave a mutant silently unmutated).
struct Mutant {
    const char* what;
    std::size_t part; // in decoderParts()
    std::string from, to;
};

std::string constantLine(const char* name, std::uint32_t value) {
    return "const uint " + std::string(name) + " = " + std::to_string(value) + "u;";
}

std::vector<Mutant> mutants() {
    return {
        {"kLinkMask - 1", 0, constantLine("kLinkMask", kLinkMask),
         constantLine("kLinkMask", kLinkMask - 1)},
        {"kLinkOutsideBrick - 1", 0, constantLine("kLinkOutsideBrick", kLinkOutsideBrick),
         constantLine("kLinkOutsideBrick", kLinkOutsideBrick - 1)},
        {"kFlagBit << 1", 0, constantLine("kFlagBit", kFlagBit),
         constantLine("kFlagBit", kFlagBit << 1)},
        {"kLastBit >> 1", 0, constantLine("kLastBit", kLastBit),
         constantLine("kLastBit", kLastBit >> 1)},
        {"kShapeShift - 1", 0, constantLine("kShapeShift", kShapeShift),
         constantLine("kShapeShift", kShapeShift - 1)},
        {"kShapeLongFan - 1", 0, constantLine("kShapeLongFan", kShapeLongFan),
         constantLine("kShapeLongFan", kShapeLongFan - 1)},
        {"kCountMask >> 1", 0, constantLine("kCountMask", kCountMask),
         constantLine("kCountMask", kCountMask >> 1)},
        {"kTriangleCountShift + 1", 0, constantLine("kTriangleCountShift", kTriangleCountShift),
         constantLine("kTriangleCountShift", kTriangleCountShift + 1)},
        {"16-bit stream words rounded down", 2, "(nIndices + 1u) / 2u", "nIndices / 2u"},
        {"the high half at shift 8", 2, "((i & 1u) * 16u)", "((i & 1u) * 8u)"},
        {"no terminator skip", 2, "isLast(tsfslWords[base + face]) ? 2u : 0u",
         "isLast(tsfslWords[base + face]) ? 1u : 0u"},
        {"the base ignored in recordIndex", 2, "tsfslWords[base + stream + i]",
         "tsfslWords[stream + i]"},
    };
}

TEST_F(GlslFaceRecord, EveryMutantIsCaught) {
    for (const Mutant& m : mutants()) {
        std::vector<viewer::ShaderSource> parts = decoderParts();
        std::string text(parts[m.part].text);
        const std::size_t at = text.find(m.from);
        ASSERT_NE(at, std::string::npos)
            << m.what << ": '" << m.from << "' not in " << parts[m.part].name;
        text.replace(at, m.from.size(), m.to);
        parts[m.part].text = text;
        const GpuResult gpu = runKernel(parts, words_, jobs_);
        std::string report;
        const std::size_t differences = compare(jobs_, gpu, report);
        EXPECT_GT(differences, 0u) << "mutant not caught: " << m.what;
        std::cout << "mutant " << m.what << ": " << differences << " differences\n";
    }
}

// A shader that does not compile: GlError names the program, the stage, the part and its line.
TEST(ShaderProgram, ACompileErrorNamesThePartAndLine) {
    const std::vector<viewer::ShaderSource> parts = {
        viewer::shaders::kFaceRecordConstants,
        {"broken.comp",
         "layout(local_size_x = 1) in;\nvoid main() {\n    undeclaredThing = 1u;\n}\n"}};
    try {
        (void)viewer::ShaderProgram::compute("broken", parts);
        FAIL() << "a broken shader compiled";
    } catch (const viewer::GlError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("shader program broken: the compute shader does not compile"),
                  std::string::npos)
            << what;
        EXPECT_NE(what.find("\nbroken.comp:3: "), std::string::npos) << what; // its line 3
        EXPECT_NE(what.find("undeclaredThing"), std::string::npos) << what;   // the driver's log
    }
}

} // namespace

int main(int argc, char** argv) {
    return tsfsl::test::glsl::runWithGlContext(argc, argv, "test_glsl_face_record");
}
