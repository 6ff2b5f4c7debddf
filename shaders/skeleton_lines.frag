#version 460
// Line colours are display values already (written into the 8-bit sRGB-encoded target as is).
layout(location = 0) in vec3 in_colour;
layout(location = 0) out vec4 out_colour;

void main() { out_colour = vec4(in_colour, 1.0); }
