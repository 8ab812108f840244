# Sourced by the e2e runners (run_e2e.sh, run_gltf_e2e.sh): exits 77 (CTest: skipped) when node 20+,
# /usr/bin/chromium or this folder's npm packages (playwright-core, three) cannot be had; installs the
# packages on first use. Needs HERE (this folder) and SKIP (77) set.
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
