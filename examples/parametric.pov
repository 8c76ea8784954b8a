// Parametric surfaces and a light group, in POV-Ray's language: a Möbius
// strip, a spiral sheet cut by its box and a sphere by its angles cut by
// its box. The sphere sits in a light group: only its own warm light and
// (with global_lights on) the scene's lights reach it.
//   luz render examples/parametric.pov --width 640 --height 480 --antialias 0.3 --output parametric.png
#version 3.7;
global_settings { assumed_gamma 1 }
camera { location <0, 3, -7> look_at <0, 0, 0> angle 45 }
light_source { <-5, 10, -8> rgb 1 }
light_source { <5, 3, -8> rgb 0.4 }
background { rgb <0.2, 0.3, 0.4> }
plane { y, -2 pigment { checker rgb 0.75 rgb 0.55 } }

// The Möbius strip (as in POV-Ray's portfolio/allobjects.pov).
parametric {
  function { cos(u) + v*cos(u/2)*cos(u) }
  function { sin(u) + v*cos(u/2)*sin(u) }
  function { v*sin(u/2) }
  <0, -0.3>, <2*pi, 0.3>
  contained_by { box { <-2, -2, -2>, <2, 2, 2> } }
  accuracy 0.001
  rotate <-60, 33, 0>
  translate <-1.4, 0, 0>
  pigment { rgb <1, 0.5, 0.3> }
  finish { specular 0.4 }
}

parametric {
  function { u*v*sin(15*v) }, function { v }, function { u*v*cos(15*v) }
  <0, 0>, <1, 1>
  contained_by { box { <-1, -1, -1>, <1, 1, 1> } }
  // POV-Ray needs these (or a max_gradient above the functions' slopes, 15
  // here) to find the whole sheet; luz finds it either way.
  accuracy 0.005
  precompute 15 x, y, z
  rotate 180*x
  translate <1.5, 0.5, 0>
  pigment { rgb <0.4, 0.9, 0.5> }
}

light_group {
  parametric {
    function { 0.8*sin(u)*cos(v) }, function { 0.8*cos(u) }, function { 0.8*sin(u)*sin(v) }
    <0, 0>, <pi, 2*pi>
    contained_by { box { <-1, -0.5, -1>, <1, 1, 1> } }
    translate <0, -1.2, 1.5>
    pigment { rgb <0.3, 0.5, 1> }
    finish { phong 0.6 }
  }
  light_source { <3, 0, -2> rgb <1, 0.5, 0.2> }
  global_lights on
}
