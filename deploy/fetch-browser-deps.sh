#!/usr/bin/env bash
# Puts the browser test's one npm dependency (playwright-core, no dependencies of its own) into
# tests/browser/node_modules at the version and sha512 that tests/browser/package-lock.json pins.
#
# Why not `npm ci`: Debian's npm package brings about 400 node-* packages onto a fresh machine,
# a minute or two of deploy/test.sh for one tarball. This fetches the same tarball from the npm
# registry, refuses it unless its sha512 is the lock file's `integrity`, and unpacks it where npm
# would. With npm installed, `npm ci` in tests/browser does the same.
set -euo pipefail
cd "$(dirname "$0")/../tests/browser"
lock=package-lock.json
read -r name version integrity < <(node -e '
  const lock = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
  const deps = Object.entries(lock.packages).filter(([k]) => k.startsWith("node_modules/"));
  if (deps.length !== 1) { console.error("expected one locked package, found " + deps.length); process.exit(1); }
  const [key, p] = deps[0];
  if (!/^sha512-/.test(p.integrity || "")) { console.error(key + ": no sha512 integrity"); process.exit(1); }
  console.log(key.slice("node_modules/".length), p.version, p.integrity.slice("sha512-".length));
' "$lock")

target=node_modules/$name
if [ -f "$target/package.json" ] && [ "$(node -p "require('./$target/package.json').version")" = "$version" ]; then
  echo "fetch-browser-deps: $name $version is there"
  exit 0
fi

registry=${NPM_CONFIG_REGISTRY:-https://registry.npmjs.org}
url="${registry%/}/$name/-/$name-$version.tgz"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
curl -fsSL --retry 3 -o "$tmp/package.tgz" "$url"
got=$(node -e 'process.stdout.write(require("crypto").createHash("sha512")
  .update(require("fs").readFileSync(process.argv[1])).digest("base64"))' "$tmp/package.tgz")
if [ "$got" != "$integrity" ]; then
  echo "fetch-browser-deps: $url does not have the sha512 $lock pins (got $got)" >&2
  exit 1
fi
mkdir -p "$tmp/unpacked"
tar -xzf "$tmp/package.tgz" -C "$tmp/unpacked" --no-same-owner
rm -rf "$target"
mkdir -p node_modules
mv "$tmp/unpacked/package" "$target"
echo "fetch-browser-deps: $name $version from $url"
