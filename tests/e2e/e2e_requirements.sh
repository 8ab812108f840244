# Sourced by the e2e runners (run_e2e.sh, run_gltf_e2e.sh): exits 77 (CTest: skipped) when node 20+,
# /usr/bin/chromium, this folder's npm packages (playwright-core, three) or web/'s (three, the editor's
# 3D view) cannot be had; installs them on first use. Needs HERE (this folder) and SKIP (77) set.
command -v node >/dev/null || { echo "SKIP: node is not installed"; exit $SKIP; }
NODE_MAJOR=$(node -p 'process.versions.node.split(".")[0]')
((NODE_MAJOR >= 20)) || { echo "SKIP: node $(node --version) is too old for playwright-core (needs 20+)"; exit $SKIP; }
[[ -x /usr/bin/chromium ]] || { echo "SKIP: /usr/bin/chromium is not installed (apt-get install chromium)"; exit $SKIP; }
if [[ ! -f $HERE/node_modules/playwright-core/package.json || ! -f $HERE/node_modules/three/package.json ]]; then
  echo "installing playwright-core and three into $HERE/node_modules"
  if ! (cd "$HERE" && { npm ci --no-audit --no-fund --loglevel=error || npm install --no-audit --no-fund --loglevel=error; }); then
    echo "SKIP: npm could not install playwright-core and three (offline?)"
    exit $SKIP
  fi
fi
# The editor's three.js (web/package.json), as vmocap.sh installs it.
WEB=$(cd "$HERE/../../web" && pwd)
if [[ ! -f $WEB/node_modules/three/build/three.module.js ]]; then
  echo "installing three into $WEB/node_modules"
  (cd "$WEB" && npm ci --no-audit --no-fund --loglevel=error) || { echo "SKIP: npm could not install three in web/"; exit $SKIP; }
fi
