#!/usr/bin/env bash
# Regenerates the screenshots of the README and docs/ in the real viewer:
#   docs/screenshots.sh [OUTDIR]   (default docs/)
# Needs the `rerun` CLI (pip install rerun-sdk==0.36.3) and ../shared/tools/rrd-screenshot,
# or any tool with its interface in $SCREENSHOT.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs}
shot=${SCREENSHOT:-../shared/tools/rrd-screenshot}
tmp=$(mktemp -d)
bin=target/release/hyrecro
cargo build --release --quiet
"$bin" --quiet --save "$tmp/example1.rrd"
"$bin" run --example 2 --no-trajectory --inspect-barriers 0 --closed-postures 1 --no-decision-spaces --quiet --save "$tmp/fig7.rrd"
"$bin" run --scene assets/scenes/example1_3d.toml --inspect-barriers 0 --closed-postures 0 --no-decision-spaces --quiet --save "$tmp/volume.rrd"
"$bin" node --example 1 --at 10,20 --quiet --save "$tmp/node.rrd"
"$bin" node --example 1 --at -20,20 --quiet --save "$tmp/blocked_node.rrd"
"$bin" forward --quiet --save "$tmp/forward.rrd"
"$bin" plan --scene assets/scenes/example1_lift.toml --quiet --out "$tmp/plan.json" --save "$tmp/plan.rrd"
"$bin" plan --scene assets/scenes/example1_sweep_z.toml --quiet --out "$tmp/stack.json" --save "$tmp/stack.rrd"
"$bin" plan --example 2 --from 40,0,0@rz=0 --to 65,40,0@rz=90 --quiet --out "$tmp/beams.json" --save "$tmp/beam_to_beam.rrd"
"$bin" climb --no-gravity --structure assets/structures/warren_truss.toml --quiet --out "$tmp/climb.json" --save "$tmp/climb.rrd"
"$bin" climb --no-gravity --structure assets/structures/tower.toml --quiet --out "$tmp/tower.json" --save "$tmp/climb_tower.rrd"
"$bin" climb --no-gravity --structure assets/structures/pratt_bridge.toml --quiet --out "$tmp/bridge.json" --save "$tmp/climb_bridge.rrd"
"$bin" run --example 3 --method certified --quiet --save "$tmp/certified.rrd"
"$bin" sweep --example 1 --example 2 --vary geometry.t=12:20:9 --vary limits.phi_max_deg=60:90:7 --grid 41x26 --quiet --out "$tmp/sweep"
cp "$tmp/sweep/sweep.rrd" "$tmp/sweep.rrd"
for name in example1 fig7 volume node blocked_node forward plan stack beam_to_beam climb climb_tower climb_bridge certified sweep; do
  "$shot" "$tmp/$name.rrd" "$out/$name.png"
  # At most 1600×1000, as committed.
  python3 -c "import sys; from PIL import Image; im = Image.open(sys.argv[1]); im.thumbnail((1600, 1000)); im.save(sys.argv[1])" "$out/$name.png"
done
# The same climb in a browser: `hyrecro serve` and headless chromium.
python3 tests/browser/serve_check.py "$bin" "$tmp/climb_tower.rrd" "$tmp/browser"
cp "$tmp/browser/serve.png" "$out/climb_browser.png"
python3 -c "import sys; from PIL import Image; im = Image.open(sys.argv[1]); im.thumbnail((1600, 1000)); im.save(sys.argv[1])" "$out/climb_browser.png"
ls -la "$tmp"
