// VsBufferRaster's polygon passes (vsbuffer paper §2 "Buffered Polygon Drawing", Fig. 3 and 4):
// a triangle corner in the frame that looks down onto the scanline's sweep plane. The buffer's x
// is the image's column, its y the depth along the rays, and the depth test's z the height above
// the plane, within one largest cell of it: below it in pass 0 (near at the plane), above it in
// pass 1 (far at the plane). Perspective views divide by the view depth w, so that the buffer's
// columns are the image's columns, its rows uniform in 1/w, and its z the height in the slope of
// the rays (y / w) above that of the scanline's plane.
layout(location = 0) in vec3 aPosition; // relative to VsBufferGeometry::origin
layout(location = 1) in uint aCell;

uniform mat4 uToView;     // to (right, up, direction) coordinates about the eye
uniform int uPerspective;
uniform float uColumnScale; // clip x per view x: 2 / (width * pixel width at depth 1)
uniform vec2 uRowMap;       // clip y = uRowMap.x * view z + uRowMap.y (this part's rows)
uniform float uPlane;       // the scanline's plane: view y (orthographic), y / z (perspective)
uniform float uHeightScale; // 2 / the largest cell's height
uniform int uPass;          // 0: below the plane, 1: above

flat out uint vCell;

void main() {
    vec3 v = (uToView * vec4(aPosition, 1.0)).xyz;
    float w = uPerspective != 0 ? v.z : 1.0;
    float h = v.y - uPlane * w; // the height above the plane, times w
    float z = (uPass == 0 ? -w : w) - h * uHeightScale;
    gl_Position = vec4(uColumnScale * v.x, uRowMap.x * v.z + uRowMap.y, z, w);
    vCell = aCell + 1u; // (0: no cell)
}
