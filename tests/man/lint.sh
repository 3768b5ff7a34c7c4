#!/bin/sh
# Lints one man page: sh tests/man/lint.sh man/PAGE
#
# Fails (exit 1) when
#   - `groff -man -ww -z PAGE` prints anything (every warning counts),
#   - `man -l PAGE` fails or prints anything on stderr (when man is installed),
#   - a required section is missing: NAME, SYNOPSIS, DESCRIPTION, EXIT STATUS, EXAMPLES and
#     SEE ALSO for section 1; NAME, DESCRIPTION and SEE ALSO for section 7,
#   - the sections it has are out of man-pages(7) order.
# Exit 2 for bad usage (no such page).
set -u

page=${1:?usage: lint.sh PAGE}
if [ ! -r "$page" ]; then
  echo "lint.sh: cannot read '$page'" >&2
  exit 2
fi
name=$(basename "$page")
status=0
fail() {
  echo "lint.sh: $name: $*" >&2
  status=1
}

out=$(LC_ALL=C groff -man -ww -z "$page" 2>&1)
if [ -n "$out" ]; then
  fail "groff -man -ww -z printed:"
  printf '%s\n' "$out" >&2
fi

if command -v man >/dev/null 2>&1; then
  if ! err=$(MANWIDTH=80 LC_ALL=C man -l "$page" 2>&1 >/dev/null); then
    fail "man -l cannot render it"
  fi
  if [ -n "$err" ]; then
    fail "man -l printed:"
    printf '%s\n' "$err" >&2
  fi
fi

# The section headings in source order, quotes removed.
sections=$(sed -n 's/^\.SH[ 	]*//p' "$page" | sed 's/^"//; s/"[ 	]*$//')

case "$name" in
  *.7) required="NAME|DESCRIPTION|SEE ALSO" ;;
  *) required="NAME|SYNOPSIS|DESCRIPTION|EXIT STATUS|EXAMPLES|SEE ALSO" ;;
esac
old_ifs=$IFS
IFS='|'
for s in $required; do
  if ! printf '%s\n' "$sections" | grep -qx "$s"; then
    fail "no \"$s\" section"
  fi
done
IFS=$old_ifs

# man-pages(7) order; sections not in this list (COMMON OPTIONS, DIAGNOSTICS) may sit anywhere.
order="NAME
SYNOPSIS
CONFIGURATION
DESCRIPTION
OPTIONS
EXIT STATUS
RETURN VALUE
ERRORS
ENVIRONMENT
FILES
ATTRIBUTES
VERSIONS
STANDARDS
HISTORY
NOTES
CAVEATS
BUGS
EXAMPLES
AUTHORS
REPORTING BUGS
COPYRIGHT
SEE ALSO"
last=0
last_name=""
while IFS= read -r s; do
  [ -n "$s" ] || continue
  rank=$(printf '%s\n' "$order" | grep -nx "$s" | cut -d: -f1)
  [ -n "$rank" ] || continue
  if [ "$rank" -lt "$last" ]; then
    fail "section \"$s\" comes after \"$last_name\" (man-pages(7) order)"
  fi
  last=$rank
  last_name=$s
done <<EOF
$sections
EOF

exit $status
