#!/bin/bash
# Runs the EXAMPLES of one man page as a test: bash tests/man/run_examples.sh man/PAGE
#
# Environment: EQ_BIN = folder of the eq-* binaries (put first on PATH; default: PATH as is),
# EQ_SOURCE_DIR = repo root (default: two folders up from this script).
#
# What counts as an example: inside every .EX ... .EE block of the page, a line that starts
# with "$ " is a command; a command line ending in a backslash continues on the next line.
# A line "(exit status N)" after a command (before the next) says the command must exit with
# exactly N; otherwise it must exit 0. The other lines after a command, up to the next command
# or the block's end, are its output as the page prints it: when there are any, what the
# command writes on stdout and stderr together must match them by the rules of
# tests/man/match_output.pl (white space does not count; "..." stands for any text). Roff
# requests inside a block are ignored. Roff escapes in commands are undone: \- -> -,
# \e -> \, \(aq -> ', \(dq -> ", \(rs -> \, \(ga -> `, \(ti -> ~, \(ha -> ^, \& -> nothing,
# "\ " -> space.
#
# The commands run in order (later ones may use earlier ones' files) in one fresh temporary
# folder that holds the fixtures of tests/man/fixtures.sh:
#   photo.png camera.png coins.png height.pfm a.pam b.pam scene.png pick_policy.py stream_policy.py
#   pick.schema.json step.schema.json demo.schema.json, and rlds/ and libero.hdf5 for eq-dataset.1
# each as `bash -e -o pipefail -c COMMAND`, stdin from /dev/null, at most 300 s.
#
# With EQ_EXAMPLES_VERBOSE=1, each command and its output are printed (to compare the output
# with the page's).
#
# Exit 0 when every command exits as expected; 1 when one does not (saying which page, which
# command, and its output); 2 for bad usage or when the fixtures cannot be made.
set -uo pipefail

page=${1:?usage: run_examples.sh PAGE}
[ -r "$page" ] || { echo "run_examples.sh: cannot read '$page'" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
export EQ_SOURCE_DIR=${EQ_SOURCE_DIR:-$(cd "$here/../.." && pwd)}
if [ -n "${EQ_BIN:-}" ]; then
  EQ_BIN=$(cd "$EQ_BIN" && pwd)
  export PATH="$EQ_BIN:$PATH"
fi
name=$(basename "$page")

tmp=$(mktemp -d "${TMPDIR:-/tmp}/eq-man-examples.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/work" "$tmp/cmds"

bash "$here/fixtures.sh" "$tmp/work" "$name" || { echo "run_examples.sh: $name: cannot make the fixtures" >&2; exit 2; }

# Extract the commands: cmds/N holds command N, cmds/N.status its expected status, cmds/N.line
# the page line it starts on.
perl - "$page" "$tmp/cmds" <<'EOF' || { echo "run_examples.sh: $name: cannot read the examples" >&2; exit 2; }
use strict;
use warnings;
my ($page, $out) = @ARGV;
my %named = ('aq' => "'", 'dq' => '"', 'rs' => '\\', 'ga' => '`', 'ti' => '~', 'ha' => '^',
             'em' => '--', 'en' => '-', 'hy' => '-', 'mi' => '-');
sub unescape {
  my ($s) = @_;
  $s =~ s{\\(\((..)|\[([^\]]*)\]|f(?:\[[^\]]*\]|\(..|.)|.)}{
    my ($all, $two, $long) = ($1, $2, $3);
    my $name = defined $two ? $two : $long;
    if (defined $name) {
      exists $named{$name} or die "$page: unknown escape \\$all in an example\n";
      $named{$name};
    } elsif ($all =~ /^f/) { '' }
    elsif ($all eq '-') { '-' }
    elsif ($all eq 'e') { '\\' }
    elsif ($all eq '&') { '' }
    elsif ($all eq ' ') { ' ' }
    elsif ($all eq '\\') { '\\' }
    else { die "$page: unknown escape \\$all in an example\n" }
  }ge;
  return $s;
}
open(my $in, '<', $page) or die "$page: $!\n";
my ($in_block, $continued, $last) = (0, 0, undef);
my @cmds;
while (my $line = <$in>) {
  chomp $line;
  if ($line =~ /^\.EX\b/) { ($in_block, $continued, $last) = (1, 0, undef); next; }
  if ($line =~ /^\.EE\b/) {
    die "$page:$.: a command ends with a backslash at the end of its block\n" if $continued;
    ($in_block, $last) = (0, undef);
    next;
  }
  next unless $in_block;
  next if $line =~ /^[.']/;    # requests and comments
  my $text = unescape($line);
  if ($continued) {
    $cmds[-1]{text} .= "\n$text";
    $continued = $text =~ /\\$/;
    next;
  }
  if ($text =~ /^\$ (.*)$/) {
    push @cmds, {text => $1, status => 0, line => $.};
    $continued = $1 =~ /\\$/;
    $last = $#cmds;
    next;
  }
  if (defined $last && $text =~ /^\(exit status (\d+)\)\s*$/) {
    $cmds[$last]{status} = $1;
    next;
  }
  # Any other line after a command, up to the next command or the block's end, is its output.
  $cmds[$last]{out} .= "$text\n" if defined $last;
}
my $n = 0;
for my $c (@cmds) {
  ++$n;
  my @files = (['', $c->{text} . "\n"], ['.status', "$c->{status}\n"], ['.line', "$c->{line}\n"]);
  push @files, ['.out', $c->{out}] if defined $c->{out} && $c->{out} =~ /\S/;
  for (@files) {
    open(my $f, '>', "$out/$n$_->[0]") or die "$out/$n: $!\n";
    print $f $_->[1];
    close $f;
  }
}
EOF

count=$(find "$tmp/cmds" -name '*.status' | wc -l)
if [ "$count" -eq 0 ]; then
  echo "run_examples.sh: $name: no examples (\"\$ \" lines inside .EX/.EE)" >&2
  exit 1
fi

failed=0
for ((n = 1; n <= count; ++n)); do
  cmd=$(cat "$tmp/cmds/$n")
  want=$(cat "$tmp/cmds/$n.status")
  line=$(cat "$tmp/cmds/$n.line")
  # stdout and stderr into one file, in the order a terminal shows them.
  (cd "$tmp/work" && timeout 300 bash -e -o pipefail -c "$cmd") </dev/null >"$tmp/output" 2>&1
  got=$?
  if [ "${EQ_EXAMPLES_VERBOSE:-0}" = 1 ]; then
    printf '$ %s\n' "$cmd"
    cat "$tmp/output"
    [ "$got" -eq 0 ] || echo "(exit status $got)"
  fi
  if [ "$got" -ne "$want" ]; then
    echo "run_examples.sh: $name:$line: example $n exited $got, expected $want:" >&2
    printf '  $ %s\n' "$cmd" >&2
    if [ -s "$tmp/output" ]; then
      echo "  its output:" >&2
      head -n 20 "$tmp/output" | sed 's/^/    /' >&2
    fi
    failed=1
    break  # later examples may need this one's output
  fi
  if [ -f "$tmp/cmds/$n.out" ] && ! perl "$here/match_output.pl" "$tmp/cmds/$n.out" "$tmp/output" 2>"$tmp/mismatch"; then
    echo "run_examples.sh: $name:$line: example $n printed other than the page says:" >&2
    printf '  $ %s\n' "$cmd" >&2
    cat "$tmp/mismatch" >&2
    failed=1
    break
  fi
done

if [ "$failed" -ne 0 ]; then
  exit 1
fi
echo "run_examples.sh: $name: $count examples passed"
exit 0
