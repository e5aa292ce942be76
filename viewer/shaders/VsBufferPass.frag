// VsBufferRaster's polygon passes: the cell's id as the pixel's value (paper §2: the ids as
// colours; here a 32-bit integer target), flat, no blending.
flat in uint vCell;
layout(location = 0) out uint oCell;

void main() {
    oCell = vCell;
}
