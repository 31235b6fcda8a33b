#!/usr/bin/env bash
# vlf.caustic_cli: the light a planar mirror throws onto the floor (its caustic, an L S D E path)
# is in the VLF where the geometry puts it, as in the reference path tracer (docs/vlf.md, "Light
# from the mirror"). caustic_scene.py's room is baked twice, the mirror with Ks 0.85 and black;
# the difference of the two renders from straight above the floor is the mirror's light
# (caustic_patch.py: its flux, centroid and spread once the broad term is taken away, and the
# share inside the geometric patch, the mirror seen from the light's image). The same for two
# path-traced images (the same seeds, so a path differs only once it meets the mirror), and for
# --direct bakes. Checks that could fail: the reference's patch lies on the one-bounce
# prediction; the VLF's patch (both bakes) lies on the reference's, with its flux and spread.
# usage: caustic_cli_test.sh VLF_BINARY
set -u
VLF=$1
here=$(cd "$(dirname "$0")" && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
mkdir -p "$T/with" "$T/black"
python3 "$here/caustic_scene.py" "$T/with" 0.85 && python3 "$here/caustic_scene.py" "$T/black" 0 ||
  fail "caustic_scene.py"
CAM=$(python3 -c "import sys; sys.path.insert(0, '$here'); import caustic_patch as P; print(' '.join(P.CAMERA))")
for s in with black; do
  "$VLF" bake "$T/$s/caustic.obj" --threads 2 -o "$T/$s.vlf" > "$T/bake.log" 2>&1 ||
    fail "bake $s: $(tail -1 "$T/bake.log")"
  "$VLF" bake "$T/$s/caustic.obj" --threads 2 --direct -o "$T/$s.direct.vlf" > "$T/bake.log" 2>&1 ||
    fail "bake --direct $s: $(tail -1 "$T/bake.log")"
  for b in $s $s.direct; do
    # shellcheck disable=SC2086
    "$VLF" render "$T/$b.vlf" $CAM --cpu -o "$T/$b" > /dev/null 2>&1 || fail "render $b"
  done
  # shellcheck disable=SC2086
  "$VLF" reference "$T/$s/caustic.obj" $CAM --spp 96 --threads 2 --seed 7 -o "$T/ref.$s" \
    > /dev/null 2>&1 || fail "reference $s"
done
cd "$here" || exit 1
python3 - "$T" <<'PY' || fail "the mirror's light is not where it should be (above)"
import sys
import caustic_patch as P
T = sys.argv[1]
ref = P.measure(f"{T}/ref.with.pfm", f"{T}/ref.black.pfm")
print(P.line("reference", ref))
bad = []
pred = ref["predicted"]
def off(a, b):
    return max(abs(a[0] - b[0]), abs(a[1] - b[1]))
# The path tracer against the geometry: the patch is the light's image seen through the mirror.
if off(ref["centroid"], pred["centroid"]) > 0.06:
    bad.append("reference: the patch's centroid is > 6 cm from the one-bounce prediction")
if ref["inside"] < 0.75 or ref["mean_inside"] < 5 * ref["mean_rest"]:
    bad.append("reference: the patch is not inside the geometric patch")
if not 0.9 < ref["flux"] / pred["flux"] < 1.6:
    bad.append("reference: the patch's flux is not 0.9-1.6 x the one-bounce prediction")
for name in ("with", "with.direct"):
    v = P.measure(f"{T}/{name}.pfm", f"{T}/{name.replace('with', 'black')}.pfm")
    label = "vlf" + (" --direct" if "direct" in name else "")
    print(P.line(label, v))
    print(f"{label} / reference: flux {v['flux'] / ref['flux']:.2f}, centroid off by "
          f"{100 * off(v['centroid'], ref['centroid']):.1f} cm, spread "
          f"{v['spread'][0] / ref['spread'][0]:.2f}, {v['spread'][1] / ref['spread'][1]:.2f}")
    if off(v["centroid"], ref["centroid"]) > 0.05:
        bad.append(f"{label}: the patch's centroid is > 5 cm from the reference's")
    if not 0.75 < v["flux"] / ref["flux"] < 1.33:
        bad.append(f"{label}: the patch's flux is not 0.75-1.33 x the reference's")
    if any(not 0.75 < v["spread"][i] / ref["spread"][i] < 1.33 for i in (0, 1)):
        bad.append(f"{label}: the patch's spread is not 0.75-1.33 x the reference's")
    if v["inside"] < 0.75:
        bad.append(f"{label}: < 75 % of the patch inside the geometric patch")
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
echo "caustic_cli: the planar mirror's light patch in the VLF and in the reference, where the geometry puts it"
