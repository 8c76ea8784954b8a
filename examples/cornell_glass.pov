// Mitsuba 3's Cornell box (as ../shared/scenes/cornell_box.pov builds it) with
// the short box replaced by a glass sphere of index 1.5: the photon method's
// test scene. The sphere focuses the ceiling light into a caustic on the
// floor, which path tracing finds slowly and the caustic map directly.
// Compare: luz render cornell_glass.pov --method path --spp 1024
//          luz render cornell_glass.pov --method photon --photons 1000000 --spp 64
#version 3.7;
global_settings {
  assumed_gamma 1.0
  max_trace_level 8
  radiosity { pretrace_start 0.08 pretrace_end 0.004 count 800 nearest_count 10
              error_bound 0.4 recursion_limit 7 low_error_factor 0.5 gray_threshold 0
              brightness 1 }
}
camera {
  perspective
  location <0, 0, -3.9>
  look_at <0, 0, 0>
  up y
  right x
  angle 39.3077
}

#declare CBWhite = texture { pigment { rgb <0.885809, 0.698859, 0.666422> } finish { ambient 0 diffuse 1 specular 0 } }
#declare CBGreen = texture { pigment { rgb <0.105421, 0.37798, 0.076425> } finish { ambient 0 diffuse 1 specular 0 } }
#declare CBRed   = texture { pigment { rgb <0.570068, 0.043014, 0.044371> } finish { ambient 0 diffuse 1 specular 0 } }

// floor
polygon { 5, <-1, -1, -1>, <1, -1, -1>, <1, -1, 1>, <-1, -1, 1>, <-1, -1, -1> texture { CBWhite } }
// ceiling
polygon { 5, <-1, 1, 1>, <1, 1, 1>, <1, 1, -1>, <-1, 1, -1>, <-1, 1, 1> texture { CBWhite } }
// back
polygon { 5, <-1, -1, 1>, <1, -1, 1>, <1, 1, 1>, <-1, 1, 1>, <-1, -1, 1> texture { CBWhite } }
// green-wall
polygon { 5, <1, -1, 1>, <1, -1, -1>, <1, 1, -1>, <1, 1, 1>, <1, -1, 1> texture { CBGreen } }
// red-wall
polygon { 5, <-1, -1, -1>, <-1, -1, 1>, <-1, 1, 1>, <-1, 1, -1>, <-1, -1, -1> texture { CBRed } }

// the light
polygon { 5, <-0.23, 0.99, 0.18>, <0.23, 0.99, 0.18>, <0.23, 0.99, -0.2>, <-0.23, 0.99, -0.2>, <-0.23, 0.99, 0.18>
  pigment { rgb <0.885809, 0.698859, 0.666422> }
  finish { ambient 0 diffuse 1 emission rgb <20.757296, 20.014481, 10.134074> }
}

// the tall box
box { <-1, -1, -1>, <1, 1, 1> matrix <0.284910, 0.000000, 0.093949, 0.000000, 0.610000, 0.000000, -0.093949, 0.000000, 0.284910, -0.330000, -0.400000, 0.280000> texture { CBWhite } }

// the glass sphere, where the short box stood
sphere { <0.335, -0.65, -0.38>, 0.35
  pigment { rgbf <1, 1, 1, 1> }
  finish { ambient 0 diffuse 0 specular 0 reflection { 0, 1 fresnel on } conserve_energy }
  interior { ior 1.5 }
}
