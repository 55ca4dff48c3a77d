#!/usr/bin/env bash
# deploy/fetch-browser-deps.sh against a registry of our own on loopback (a node HTTP server over a
# temporary directory): it unpacks a package whose sha512 is the lock file's, leaves an installed
# one alone, and refuses a tarball whose sha512 differs (or a missing one) with a message and a
# non-zero exit, keeping what was installed before.
# Usage: fetch_browser_deps_test.sh SCRIPT
set -euo pipefail
script=$1
work=$(mktemp -d)
server_pid=
cleanup() {
  [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
status=0
fail() { echo "FAIL: $*"; status=1; }

repo=$work/repo registry=$work/registry
mkdir -p "$repo/deploy" "$repo/tests/browser" "$registry/fake-pkg/-"
cp "$script" "$repo/deploy/fetch-browser-deps.sh"

# A package tarball as npm packs it: everything under package/.
pack() {  # pack VERSION
  rm -rf "$work/pack" && mkdir -p "$work/pack/package"
  printf '{"name":"fake-pkg","version":"%s"}\n' "$1" >"$work/pack/package/package.json"
  tar -czf "$registry/fake-pkg/-/fake-pkg-$1.tgz" -C "$work/pack" package
}
sha512_of() {
  node -e 'process.stdout.write(require("crypto").createHash("sha512")
    .update(require("fs").readFileSync(process.argv[1])).digest("base64"))' "$1"
}
lock() {  # lock VERSION INTEGRITY
  printf '{"lockfileVersion":3,"packages":{"":{"name":"t"},"node_modules/fake-pkg":{"version":"%s","integrity":"sha512-%s"}}}\n' \
    "$1" "$2" >"$repo/tests/browser/package-lock.json"
}
installed_version() { node -p "require('$repo/tests/browser/node_modules/fake-pkg/package.json').version" 2>/dev/null || echo none; }

# The registry: files under $registry, 404 otherwise; it prints its port once listening.
node -e '
  const http = require("http"), fs = require("fs"), path = require("path");
  const root = process.argv[1];
  http.createServer((req, res) => {
    const file = path.join(root, path.normalize(decodeURIComponent(req.url.split("?")[0])));
    fs.readFile(file, (err, data) => { if (err || !file.startsWith(root)) { res.writeHead(404); res.end(); } else { res.end(data); } });
  }).listen(0, "127.0.0.1", function () { console.log(this.address().port); });
' "$registry" >"$work/port" &
server_pid=$!
for _ in $(seq 50); do [ -s "$work/port" ] && break; sleep 0.1; done
[ -s "$work/port" ] || { echo "FAIL: the loopback registry did not start"; exit 1; }
export NPM_CONFIG_REGISTRY="http://127.0.0.1:$(cat "$work/port")"

pack 1.0.0
lock 1.0.0 "$(sha512_of "$registry/fake-pkg/-/fake-pkg-1.0.0.tgz")"
out=$(bash "$repo/deploy/fetch-browser-deps.sh" 2>&1) || fail "a package with the locked sha512 was refused: $out"
[ "$(installed_version)" = 1.0.0 ] || fail "1.0.0 not unpacked into node_modules/fake-pkg: $(installed_version)"

out=$(bash "$repo/deploy/fetch-browser-deps.sh" 2>&1) || fail "a second run failed: $out"
grep -q "is there" <<<"$out" || fail "a second run fetched again: $out"

pack 2.0.0
lock 2.0.0 "$(sha512_of "$registry/fake-pkg/-/fake-pkg-1.0.0.tgz")"  # the wrong tarball's sha512
if out=$(bash "$repo/deploy/fetch-browser-deps.sh" 2>&1); then fail "a tarball with another sha512 was accepted"; fi
grep -q "does not have the sha512" <<<"$out" || fail "no clear message for a wrong sha512: $out"
[ "$(installed_version)" = 1.0.0 ] || fail "the refused fetch touched the installed package: $(installed_version)"

lock 3.0.0 "$(sha512_of "$registry/fake-pkg/-/fake-pkg-1.0.0.tgz")"  # not in the registry
if bash "$repo/deploy/fetch-browser-deps.sh" >/dev/null 2>&1; then fail "a missing tarball was accepted"; fi
[ "$(installed_version)" = 1.0.0 ] || fail "the failed fetch touched the installed package"

printf '{"lockfileVersion":3,"packages":{"node_modules/fake-pkg":{"version":"1.0.0","integrity":"sha1-x"}}}\n' \
  >"$repo/tests/browser/package-lock.json"
rm -rf "$repo/tests/browser/node_modules"
if out=$(bash "$repo/deploy/fetch-browser-deps.sh" 2>&1); then fail "a lock file without sha512 was accepted"; fi
grep -q "no sha512 integrity" <<<"$out" || fail "no clear message for a lock without sha512: $out"

[ $status -eq 0 ] && echo "ok fetch-browser-deps: unpacks the locked package, refuses another sha512, keeps what was installed"
exit $status
