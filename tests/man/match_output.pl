#!/usr/bin/perl
# Does a command's output match what a man page prints after it?
#   perl tests/man/match_output.pl EXPECTED ACTUAL    exit 0 when it matches; 1, and where they
#                                                     part on stderr, when not
# The rules (also in tests/man/run_examples.sh): white space does not count at all (a page wraps
# a long record over lines, and sets in spaces the columns a tool separates with tabs), and
# "..." stands for any text, none included (a page shortens a record, or leaves out a figure
# that varies, such as a timing). Every other character must be there, in the page's order.
use strict;
use warnings;

sub text_of {
  my ($file) = @_;
  open(my $f, '<', $file) or die "match_output.pl: $file: $!\n";
  local $/;
  my $text = <$f>;
  $text =~ s/\s+//g;
  return $text;
}

my ($want, $got) = map { text_of($_) } @ARGV[0, 1];
my @pieces = split /\.\.\./, $want, -1;
# Match the pieces one after the other, each as early as it can (which finds a match whenever
# there is one: a piece found earlier leaves more room for the rest).
my $at = 0;
for my $n (0 .. $#pieces) {
  my $piece = $pieces[$n];
  my $found;
  if ($n == 0) {
    $found = substr($got, 0, length $piece) eq $piece ? 0 : -1;
  } elsif ($n == $#pieces) {
    my $from = length($got) - length($piece);
    $found = $from >= $at && substr($got, $from) eq $piece ? $from : -1;
  } else {
    $found = index($got, $piece, $at);
  }
  if ($found < 0) {
    # Show where they part: after the longest beginning of the piece found at the same place.
    my $from = $n == $#pieces && $n > 0 ? length($got) - length($piece) : $at;
    $from = $at if $from < $at;
    my $same = 0;
    ++$same while $same < length $piece && $from + $same < length $got
      && substr($piece, $same, 1) eq substr($got, $from + $same, 1);
    my $back = $same > 60 ? $same - 60 : 0;
    print STDERR "  the page prints:     ...", substr($piece, $back, 120), "\n",
      "  the command printed: ...", substr($got, $from + $back, 120), "\n",
      "  (white space removed; \"...\" stands for any text)\n";
    exit 1;
  }
  $at = $found + length $piece;
}
exit 0 if @pieces > 1 || $at == length $got;
print STDERR "  the command printed more than the page: ...", substr($got, $at, 160), "\n";
exit 1;
