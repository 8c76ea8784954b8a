#!/usr/bin/env bash
# Renders the user guide's pictures (docs/images/) with luz, from the repository root:
#   bash docs/make_pictures.sh [LUZ]
# Needs ../shared (the test scenes) and POV-Ray's sample scenes and includes (Debian
# povray-examples, povray-includes). Takes a few minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
luz=${1:-target/release/luz}
[ -x "$luz" ] || cargo build --release
out=docs/images
mkdir -p "$out"
inc=/usr/share/povray-3.7/include
samples=/usr/share/povray-3.7/scenes
W=320; H=240

pair() { # name scene [extra flags for the path tracer]
  local name=$1 scene=$2; shift 2
  "$luz" render "$scene" --width $W --height $H --antialias 0.3 --include-path "$inc" \
    --output "$out/$name.whitted.png" --quiet
  "$luz" render "$scene" --width $W --height $H --method path --spp 256 --include-path "$inc" \
    --output "$out/$name.path.png" --quiet "$@"
  echo "$name"
}

# Mitsuba's Cornell box: the path tracer and the debug methods.
cb=../shared/scenes/cornell_box.pov
"$luz" render $cb --width 256 --height 256 --method path --spp 1024 --output "$out/cornell.path.png" --quiet
"$luz" render $cb --width 256 --height 256 --method normals --spp 16 --output "$out/cornell.normals.png" --quiet
"$luz" render $cb --width 256 --height 256 --method albedo --spp 16 --output "$out/cornell.albedo.png" --quiet
"$luz" render $cb --width 256 --height 256 --method furnace --spp 64 --output "$out/cornell.furnace.png" --quiet
"$luz" render $cb --width 256 --height 256 --method path --spp 1024 --noise 0.02 --aux --output /tmp/luz-guide-cb.exr --quiet
echo cornell

# Radiosity: the Cornell box and the room (whose POV-Ray lights give the first shot).
"$luz" render $cb --width 256 --height 256 --method radiosity --output "$out/cornell.radiosity.png" --quiet
"$luz" render $cb --width 256 --height 256 --method radiosity --form-factors hemicube --output "$out/cornell.hemicube.png" --quiet
"$luz" render ../shared/scenes/radiosity_room.pov --width $W --height $H --method radiosity --patch-size 0.14 --output "$out/radiosity_room.radiosity.png" --quiet
"$luz" render $cb --width 256 --height 256 --method radiosity --view patches --patch-size 0.25 --output "$out/cornell.patches.png" --quiet
for r in 0 3; do
  name=$([ $r = 0 ] && echo coarse || echo refined)
  "$luz" render ../shared/scenes/radiosity_room.pov --width 320 --height 240 --method radiosity --patch-size 0.25 --refine $r --output "$out/radiosity_room.$name.png" --quiet
done
"$luz" render ../shared/scenes/radiosity_room.pov --width 320 --height 240 --method radiosity --patch-size 0.25 --refine 3 --view patches --output "$out/radiosity_room.refined-patches.png" --quiet
"$luz" render $cb --width 256 --height 256 --method radiosity --solver hierarchical --output "$out/cornell.hierarchical.png" --quiet
"$luz" render ../shared/scenes/caustics.pov --width 320 --height 240 --view photons --photons 300000 --output "$out/caustics.photons.png" --quiet
# Photon mapping: the Cornell box with a glass sphere by the path tracer and by
# photons (final gathering, and the global map seen directly); POV-Ray's photons
# in the classic method, and the same scene without them.
cg=examples/cornell_glass.pov
"$luz" render $cg --width 256 --height 256 --method path --spp 1024 --output "$out/cornell_glass.path.png" --quiet
"$luz" render $cg --width 256 --height 256 --method photon --photons 1000000 --spp 64 --output "$out/cornell_glass.photon.png" --quiet
"$luz" render $cg --width 256 --height 256 --method photon --photons 1000000 --spp 16 --final-gather off --output "$out/cornell_glass.global.png" --quiet
"$luz" render ../shared/scenes/caustics.pov --width 320 --height 240 --antialias 0.3 --output "$out/caustics.whitted.png" --quiet
(cd ../shared/scenes && povray +Icaustics.pov "+O$OLDPWD/$out/caustics.povray.png" +W320 +H240 +A0.3 +AM2 +R3 +WT2 -D -V >/dev/null 2>&1)
grep -v photons ../shared/scenes/caustics.pov > /tmp/luz-guide-nophotons.pov
"$luz" render /tmp/luz-guide-nophotons.pov --width 320 --height 240 --antialias 0.3 --output "$out/caustics.nophotons.png" --quiet
echo photons

# Participating media in the classic method, beside POV-Ray's own renders.
"$luz" render ../shared/scenes/godrays.pov --width 320 --height 240 --antialias 0.3 --output "$out/godrays.whitted.png" --quiet
(cd ../shared/scenes && povray +Igodrays.pov "+O$OLDPWD/$out/godrays.povray.png" +W320 +H240 +A0.3 +AM2 +R3 +WT2 -D -V >/dev/null 2>&1)
# The same room and medium by the path tracer and the photon method (volume map, final gathering).
"$luz" render ../shared/scenes/godrays.pov --width 320 --height 240 --method path --spp 1024 --output "$out/godrays.path.png" --quiet
"$luz" render ../shared/scenes/godrays.pov --width 320 --height 240 --method photon --photons 1000000 --spp 256 --output "$out/godrays.photon.png" --quiet
luz_abs=$(cd "$(dirname "$luz")" && pwd)/$(basename "$luz")
(cd $samples/interior/media && "$luz_abs" render media1.pov --width 320 --height 240 --antialias 0.3 --include-path "$inc" --output "$OLDPWD/$out/media1.whitted.png" --quiet)
(cd $samples/interior/media && povray +Imedia1.pov "+O$OLDPWD/$out/media1.povray.png" +W320 +H240 +A0.3 +WT2 "+L$inc" -D -V >/dev/null 2>&1)
echo media
"$luz" render ../shared/scenes/caustics.pov --width 320 --height 240 --view photon-density --photons 300000 --output "$out/caustics.photon-density.png" --quiet
"$luz" render $cb --width 128 --height 128 --method radiosity --view progressive --steps 4 --output "$out/cornell.progressive.png" --quiet
"$luz" render $cb --width 256 --height 256 --method radiosity --form-factors hemicube --ff-rays 4096 --view form-factors --pixel 80,200 --output "$out/cornell.form-factors.png" --quiet
# The hybrid: the radiosity solution for the diffuse terms, rays for the rest.
"$luz" render ../shared/scenes/radiosity_room.pov --width $W --height $H --method hybrid --patch-size 0.14 --output "$out/radiosity_room.hybrid.png" --quiet
"$luz" render ../shared/scenes/whitted.pov --width $W --height $H --method hybrid --antialias 0.3 --output "$out/whitted.hybrid.png" --quiet
echo radiosity

"$luz" render examples/hdr_sky.pov --width 480 --height 270 --method path --spp 256 --output "$out/hdr_sky.path.png" --quiet
echo hdr_sky

"$luz" render examples/parametric.pov --width 480 --height 360 --antialias 0.3 --output "$out/parametric.whitted.png" --quiet
povray +Iexamples/parametric.pov "+O$out/parametric.povray.png" +W480 +H360 +A0.3 +WT2 -D -V >/dev/null 2>&1
echo parametric

pair whitted ../shared/scenes/whitted.pov
pair radiosity_room ../shared/scenes/radiosity_room.pov
pair soft_shadows ../shared/scenes/soft_shadows.pov
pair arealit1 $samples/lights/arealit1.pov
pair spotlite $samples/lights/spotlite.pov
pair metallicreflection $samples/textures/finishes/metallicreflection.pov
pair pawns $samples/advanced/pawns.pov
pair glassthing $samples/lights/glassthing.pov
