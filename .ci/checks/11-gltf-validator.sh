#!/usr/bin/env bash
# Independent check of the glTF writer: the Khronos glTF Validator (npm
# gltf-validator) must report 0 errors and 0 warnings on a .glb file written
# in this run (infos and hints are printed but allowed).
#
# Needs (installed by .ci/run):
#   npm ci --prefix tools        # gltf-validator 2.0.0-dev.3.10, pinned in tools/package-lock.json
set -euo pipefail

if [ ! -d tools/node_modules/gltf-validator ]; then
    echo "11-gltf-validator: tools/node_modules/gltf-validator is missing; install it with:" >&2
    echo "  npm ci --prefix tools" >&2
    exit 1
fi

out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# The exporter's sample clip and the CLI's demo (what users get), VRM
# Animation, and the pointing example retargeted onto test avatars made in
# code (a 1.5 m VRM 1.0 model, a 1.9 m Mixamo-named A-pose rig).
cargo run --quiet -p gestus-export --example write_sample -- "$out"
cargo run --quiet -p gestus -- demo -o "$out/wave.glb" -o "$out/wave.vrma"
cargo run --quiet -p gestus-avatar --example write_avatar -- "$out/short.vrm" 1.5 vrm1
cargo run --quiet -p gestus-avatar --example write_avatar -- "$out/tall.glb" 1.9 mixamo 40
for model in short.vrm tall.glb; do
    cargo run --quiet -p gestus -- realize examples/point_while_speaking.xml --speech estimator \
        --avatar "$out/$model" -o "$out/point-$model.glb"
done
# The gestus figure as `realize` streams it (channels gathered as the
# frames are rendered), with the viewer's notes in its extras.
cargo run --quiet -p gestus -- realize examples/point_while_speaking.xml --speech estimator \
    -o "$out/point.glb"
node tools/validate_gltf.mjs "$out/sample.glb" "$out/wave.glb" "$out/wave.vrma" \
    "$out/point-short.vrm.glb" "$out/point-tall.glb.glb" "$out/point.glb"
