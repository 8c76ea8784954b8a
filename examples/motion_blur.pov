// Motion blur in luz (POV-Ray 3.7 has none): the camera's shutter is open from
// time 0 to time 1 and objects move by keyframes over that interval.
//
//   cargo run --release -- render examples/motion_blur.pov --width 640 --height 360
//
// camera { shutter OPEN, CLOSE  shutter_samples N }: the interval the image
//   integrates over, and how many moments each camera sample averages (they are
//   stratified over the interval; with --spp every sample has its own moment).
// motion { TIME { transformations } TIME { ... } ... }: the object's
//   transformation at each key time, applied where `motion` stands among the
//   object's modifiers; between keys translation and stretch move linearly and
//   rotation turns at an even rate (each segment by less than half a turn).
#version 3.7;
#include "colors.inc"

global_settings { assumed_gamma 1.0 }

camera {
  location <0, 2.5, -9>
  look_at <0, 1, 0>
  angle 50
  shutter 0, 1
  shutter_samples 16
}

light_source { <-6, 9, -7> color White area_light 2*x, 2*z, 3, 3 adaptive 1 jitter }
light_source { <5, 4, -6> color rgb 0.3 shadowless }

background { color rgb <0.55, 0.7, 0.9> }

plane { y, 0
  pigment { checker color rgb 0.85 color rgb 0.25 }
  finish { diffuse 0.8 ambient 0.1 }
}

// A red ball flying to the right and rising.
sphere { 0, 0.7
  pigment { color rgb <0.9, 0.15, 0.1> }
  finish { phong 0.8 phong_size 60 ambient 0.1 }
  motion {
    0 { translate <-3.1, 0.7, 0> }
    1 { translate <-2.0, 1.3, 0> }
  }
}

// A striped ball rolling along z: it turns as it goes (three keys, for the
// quarter turns).
sphere { 0, 0.8
  pigment { gradient x color_map { [0.5 color rgb <0.1, 0.3, 0.9>] [0.5 color White] } scale 0.5 }
  finish { ambient 0.1 }
  motion {
    0   { translate <1.2, 0.8, -1> }
    0.5 { rotate x*60 translate <1.2, 0.8, -0.16> }
    1   { rotate x*120 translate <1.2, 0.8, 0.68> }
  }
}

// A CSG box with a hole, spinning about y (a quarter turn).
difference {
  box { -0.6, 0.6 }
  cylinder { -z, z, 0.35 }
  pigment { color rgb <0.95, 0.75, 0.2> }
  finish { ambient 0.1 specular 0.4 }
  motion {
    0 { rotate y*0 }
    1 { rotate y*90 }
  }
  translate <3.4, 0.6, 1.5>
}

// And one that stands still, for comparison.
cone { <0, 0, 2.5>, 0.6, <0, 1.6, 2.5>, 0
  pigment { color rgb <0.2, 0.7, 0.3> }
  finish { ambient 0.1 }
}
