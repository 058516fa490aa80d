#!/bin/sh
# The image's entry point: ./run.sh with the given arguments (by default the verification job
# writing to /report), then the report made readable on the host: everything under /report is
# given to the owner of the mounted folder (as the container runs as root) and made 0644 / 0755.
# Also works with `docker run --user "$(id -u):$(id -g)"` (then the files are already the user's).
umask 022
cd /layerjam || exit 1
# with --user the HOME of an unknown uid is "/": the FFCx/matplotlib caches need a writable one
[ -w "${HOME:-/}" ] || export HOME=/tmp
./run.sh "$@" &
child=$!
trap 'kill -TERM "$child" 2>/dev/null' TERM INT HUP
wait "$child"
rc=$?
while kill -0 "$child" 2>/dev/null; do wait "$child"; rc=$?; done
if [ -d /report ]; then
  if [ "$(id -u)" = 0 ]; then
    owner=$(stat -c %u:%g /report)
    [ "$owner" = 0:0 ] || chown -R "$owner" /report
  fi
  chmod -R u+rwX,go+rX,go-w /report 2>/dev/null
fi
exit "$rc"
