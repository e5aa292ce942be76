// tsfsl-view's window (FrameDisplay.cpp): the frame's image over the whole window, and line
// overlays projected as the frame's rays are (EntryRaster.vert's projection, in double precision
// relative to the eye, so a mesh far from the origin keeps its lines on its pixels). Each stage
// is this text after a "#define STAGE_..." line.

#if defined(STAGE_IMAGE_VERTEX)
out vec2 vUv;
void main() { // one triangle that covers the window
    vec2 q = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    vUv = vec2(q.x, 1.0 - q.y); // (image rows from the top)
    gl_Position = vec4(q * 2.0 - 1.0, 0.0, 1.0);
}
#elif defined(STAGE_IMAGE_FRAGMENT)
in vec2 vUv;
uniform sampler2D uImage;
out vec4 colour;
void main() {
    colour = vec4(texture(uImage, vUv).rgb, 1.0);
}
#elif defined(STAGE_LINES_VERTEX)
layout(location = 0) in dvec3 position;
uniform bool uPerspective;
uniform dvec3 uEye, uRight, uUp, uDirection;
uniform double uPixelWidth, uPixelHeight;
uniform vec2 uSize; // the frame's pixels
void main() {
    dvec3 rel = position - uEye;
    double x = dot(rel, uRight) / uPixelWidth, y = dot(rel, uUp) / uPixelHeight;
    double w = uPerspective ? dot(rel, uDirection) : 1.0lf;
    gl_Position = vec4(float(2.0lf * x / double(uSize.x)), float(2.0lf * y / double(uSize.y)), 0.0,
                       float(w));
}
#elif defined(STAGE_LINES_FRAGMENT)
uniform vec3 uColour;
out vec4 colour;
void main() {
    colour = vec4(uColour, 1.0);
}
#endif
