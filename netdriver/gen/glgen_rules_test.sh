#!/usr/bin/env bash
# The generator refuses bad `raster` rules (semantics.txt): a name that is no GL command, a
# command that returns a value, and one that is not streamed each fail with a clear line
# (the real table passes in every build); so does a `multiindices` size rule naming a
# parameter the command does not have, an `indirect` one naming a parameter that is not
# there, an `imagename` rule whose target is no GLenum or that has no target, and a `stream`
# rule naming no command. Usage: glgen_rules_test.sh PYTHON GLGEN SEMANTICS GL_XML
set -euo pipefail
py=$1 gen=$2 sem=$3 xml=$4
work=$(mktemp -d)
mkdir -p "$work/out"
trap 'rm -rf "$work"' EXIT
check() { # RULE EXPECTED-MESSAGE
  cp "$sem" "$work/s.txt"
  echo "$1" >>"$work/s.txt"
  if "$py" "$gen" --registry "$xml" --semantics "$work/s.txt" --out "$work/out" 2>"$work/err"; then
    echo "FAIL: '$1' was accepted"; exit 1
  fi
  grep -q "$2" "$work/err" || { echo "FAIL: '$1': expected '$2', got:"; cat "$work/err"; exit 1; }
  echo "ok: '$1' -> $(head -1 "$work/err")"
}
check "raster glDrawNoSuchThing" 'names no command of gl.xml'
check "raster glGetError" 'raster: glGetError returns GLenum'
check "raster glClearTexImage" 'raster commands must be streamed: glClearTexImage is unsupported'
check "size glClearTexImage data multiindices level format drawcount" \
  'rule multiindices: glClearTexImage has no parameter "drawcount"'
check "size glClearTexImage data indirect 16 drawcount 0" \
  'rule indirect: glClearTexImage has no parameter "drawcount"'
check "imagename srcName srcLevel glCopyImageSubData" \
  'no matched command has a GLuint "srcName" and a GLenum "srcLevel"'
check "imagename srcName" 'imagename PARAM TARGET COMMAND'
check "stream glGetNoSuchThing" 'names no command of gl.xml'
