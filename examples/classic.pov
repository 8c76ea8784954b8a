// luz's bundled example: the classic ray tracing test scene, in POV-Ray's
// language. A mirror sphere, a glass sphere (refraction, total internal
// reflection), a CSG lens-cut box, a torus and a cone on a checkered floor,
// lit by two point lights. Needs only luz's bundled colors.inc.
//
//   cargo run --release -- render examples/classic.pov --width 640 --height 480
#version 3.7;
#include "colors.inc"

global_settings { assumed_gamma 1.0 max_trace_level 8 }

camera {
  location <0, 2.2, -7>
  look_at <0, 0.9, 0>
  angle 48
}

light_source { <-5, 8, -6> color White }
light_source { <6, 5, -3> color rgb <0.35, 0.35, 0.45> }

background { color rgb <0.25, 0.45, 0.8> }

plane { y, 0
  pigment { checker color rgb <0.9, 0.1, 0.1> color rgb <0.95, 0.95, 0.2> scale 0.75 }
  finish { ambient 0.08 diffuse 0.8 reflection 0.05 }
}

// mirror
sphere { <-1.6, 1.0, 1.4>, 1.0
  pigment { color rgb 0.95 }
  finish { ambient 0 diffuse 0.05 specular 0.8 roughness 0.002 reflection 0.9 }
}

// glass
sphere { <0.5, 0.85, -0.6>, 0.85
  pigment { color rgbf <1, 1, 1, 0.95> }
  finish { ambient 0 diffuse 0 specular 0.9 roughness 0.001 reflection 0.08 }
  interior { ior 1.5 }
}

// a box with a spherical bite out of it (CSG difference)
difference {
  box { <-0.6, 0, -0.6>, <0.6, 1.2, 0.6> }
  sphere { <0.6, 1.2, -0.6>, 0.55 }
  pigment { color rgb <0.2, 0.55, 0.9> }
  finish { phong 0.6 phong_size 60 }
  rotate 25*y
  translate <2.3, 0, 1.3>
}

torus { 0.5, 0.16
  pigment { color Gold }
  finish { specular 0.6 roughness 0.02 reflection 0.25 metallic }
  rotate 70*x
  translate <-0.2, 0.66, 2.3>
}

cone { <1.6, 0, -1.6>, 0.35, <1.6, 0.9, -1.6>, 0
  pigment { color rgb <0.1, 0.6, 0.25> }
  finish { phong 0.5 }
}
