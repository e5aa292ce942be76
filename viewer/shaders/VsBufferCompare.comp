// VsBufferRaster's comparison (vsbuffer paper §2, Fig. 5): where both of the scanline's buffers
// hold the same cell, that cell covers the sweep plane there, and it goes on the list of that
// pixel column. One invocation per column and run of kRowsPerInvocation rows (so that a GPU, and
// llvmpipe's threads, share a column's rows), appending the cells it meets front to back unless
// they are among the last three it appended; the lists' order is the host's to restore (the
// integration sorts the clipped cells along the ray and integrates each once). With the neighbour
// check (§4, Fig. 9) the cells of the two neighbouring columns at the same row are appended too
// (the integration drops those its ray does not cross). Lists longer than uCapacity are counted
// but not stored: the host draws the batch again with more room.
const int kRowsPerInvocation = 32;
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 0) uniform usampler2D uBelow; // pass 0
layout(binding = 1) uniform usampler2D uAbove; // pass 1
layout(std430, binding = 0) buffer Counts { uint counts[]; };
layout(std430, binding = 1) buffer Lists { uint lists[]; };

uniform int uWidth, uSlot, uCapacity, uNeighbours;
uniform ivec2 uRows; // the rows to compare: [x, y)

uint cellAt(int x, int r) {
    if (x < 0 || x >= uWidth) return 0u;
    uint a = texelFetch(uBelow, ivec2(x, r), 0).r;
    return a == texelFetch(uAbove, ivec2(x, r), 0).r ? a : 0u;
}

uint last0, last1, last2;
uint base;

void append(uint id) {
    if (id == 0u || id == last0 || id == last1 || id == last2) return;
    uint n = atomicAdd(counts[base], 1u);
    if (n < uint(uCapacity)) lists[base * uint(uCapacity) + n] = id - 1u;
    last2 = last1, last1 = last0, last0 = id;
}

void main() {
    int x = int(gl_GlobalInvocationID.x);
    int r0 = uRows.x + int(gl_GlobalInvocationID.y) * kRowsPerInvocation;
    if (x >= uWidth || r0 >= uRows.y) return;
    base = uint(uSlot * uWidth + x);
    last0 = last1 = last2 = 0u;
    int r1 = min(r0 + kRowsPerInvocation, uRows.y);
    for (int r = r0; r < r1; ++r) {
        append(cellAt(x, r));
        if (uNeighbours != 0) {
            append(cellAt(x - 1, r));
            append(cellAt(x + 1, r));
        }
    }
}
