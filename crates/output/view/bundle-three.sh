#!/usr/bin/env bash
# Makes three.min.js: the parts of three.js that the view page uses (three-entry.js),
# bundled and minified by esbuild, both from the npm registry at the versions below, and
# copies three.js's licence beside it. Needs Node.js and npm; installs into a temporary
# folder and writes only three.min.js and LICENSE-three.txt here.
# To update three.js: change THREE_VERSION, run this script, rebuild, and run the view
# test (cargo test -p loadplan --test cli_view).
set -euo pipefail
THREE_VERSION=0.187.0
ESBUILD_VERSION=0.28.2
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
npm init -y >/dev/null
npm install --no-audit --no-fund --silent "three@$THREE_VERSION" "esbuild@$ESBUILD_VERSION"
cp "$here/three-entry.js" entry.js
npx esbuild entry.js --bundle --minify --format=iife --global-name=THREE \
  --banner:js="/* three.js $THREE_VERSION (https://threejs.org), MIT licence (LICENSE-three.txt): the parts loadplan's view uses, bundled by bundle-three.sh with esbuild $ESBUILD_VERSION */" \
  --outfile="$here/three.min.js"
cp node_modules/three/LICENSE "$here/LICENSE-three.txt"
