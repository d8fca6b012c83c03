#!/bin/sh
# The teaching page in a real browser (ctest oe3d_serve_browser): teach.test.cjs drives Debian's
# chromium with playwright-core against `oe3d serve` on a fresh memory.
#
# Needs: node (the machine's Node.js, else Debian's nodejs, which `scripts/setup --tests`
# installs; playwright-core 1.61, the lock's, runs on Debian's Node.js 18), chromium (Debian
# package; OE3D_CHROMIUM, default /usr/bin/chromium), playwright-core installed by
# `scripts/setup --tests` into ${XDG_CACHE_HOME:-~/.cache}/oe3d/node (OE3D_NODE_MODULES
# overrides), the mOSD learn scenes (OE3D_DATA_DIR/mosd_learn). A missing tool is SKIPPED
# (exit 77) unless OE3D_REQUIRE_BROWSER=1; missing data is SKIPPED unless OE3D_REQUIRE_DATA=1.
# Screenshots go to OE3D_SCREENSHOTS (default a temporary folder, removed).
set -eu
: "${OE3D_CLI:?OE3D_CLI must name the oe3d program}"
: "${OE3D_SOURCE_DIR:?OE3D_SOURCE_DIR must name the source tree}"
node="${OE3D_NODE:-}"
[ -n "$node" ] && [ -x "$node" ] || node="$(command -v node || true)"
chromium="${OE3D_CHROMIUM:-/usr/bin/chromium}"
modules="${OE3D_NODE_MODULES:-${XDG_CACHE_HOME:-$HOME/.cache}/oe3d/node/node_modules}"
data="${OE3D_DATA_DIR:-$OE3D_SOURCE_DIR/../shared/data}"

skip_tool() {
    if [ "${OE3D_REQUIRE_BROWSER:-0}" = 1 ]; then
        echo "FAILED: OE3D_REQUIRE_BROWSER=1 but $1" >&2
        exit 1
    fi
    echo "SKIPPED: $1"
    exit 77
}
[ -n "$node" ] || skip_tool "node not found (scripts/setup --tests installs Debian's nodejs)"
[ -x "$chromium" ] || skip_tool "$chromium not found (apt-get install chromium: scripts/setup --tests)"
[ -f "$modules/playwright-core/package.json" ] ||
    skip_tool "playwright-core not in $modules (scripts/setup --tests installs it)"
if [ ! -d "$data/mosd_learn" ]; then
    if [ "${OE3D_REQUIRE_DATA:-0}" = 1 ]; then
        echo "FAILED: OE3D_REQUIRE_DATA=1 but $data/mosd_learn is missing" >&2
        exit 1
    fi
    echo "SKIPPED: data not found: $data/mosd_learn (set OE3D_DATA_DIR)"
    exit 77
fi
export OE3D_CHROMIUM="$chromium" OE3D_NODE_MODULES="$modules" OE3D_DATA_DIR="$data"
exec "$node" "$OE3D_SOURCE_DIR/tests/browser/teach.test.cjs"
