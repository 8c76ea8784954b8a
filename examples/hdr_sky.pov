// luz's HDR environment example: three spheres (diffuse, glossy metal, glass)
// on a floor, lit only by a Radiance HDR sky (examples/sky.hdr, made by
// examples/make_sky_hdr.py) through `sky_sphere { image_map { hdr ... map_type 1 } }`.
// The path tracer samples the sky by its brightness, so the small sun casts
// sharp shadows without fireflies:
//
//   cargo run --release -- render examples/hdr_sky.pov --method path --spp 256 --width 640 --height 360
#version 3.7;
global_settings { assumed_gamma 1.0 }

camera { location <0, 1.6, -6.5> look_at <0, 0.8, 0> right x*16/9 angle 50 }

sky_sphere { pigment { image_map { hdr "sky.hdr" map_type 1 interpolate 2 } } }

plane { y, 0 pigment { checker rgb 0.6 rgb 0.35 scale 0.8 } finish { ambient 0 diffuse 0.9 } }

sphere { <-1.8, 0.8, 0>, 0.8
  pigment { rgb <0.8, 0.3, 0.2> } finish { ambient 0 diffuse 0.9 } }
sphere { <0, 0.8, 0.6>, 0.8
  pigment { rgb <0.9, 0.75, 0.4> }
  finish { ambient 0 diffuse 0 specular 0.6 roughness 0.02 reflection { 0.8 metallic } } }
sphere { <1.8, 0.8, 0>, 0.8
  pigment { rgbf <1, 1, 1, 0.95> } finish { ambient 0 diffuse 0 reflection { 0 1 fresnel } conserve_energy }
  interior { ior 1.5 } }
