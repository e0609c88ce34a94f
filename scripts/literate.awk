# Literate C to Markdown (the Basilisk convention): a line that starts, after
# blanks, with /** opens prose, */ closes it; everything else is C code, put in
# ```c fences. A leading " * " (an asterisk and a blank, or a lone asterisk) or
# the block's indentation is stripped from prose; an asterisk that starts a
# word (*emphasis*, **bold**) stays.
# A code line `NOTEBOOK_OUTPUT();` (notebooks-c/notebook.h) ends its chunk and
# leaves the line @@NOTEBOOK-OUTPUT@@, where scripts/notebook puts what the
# program printed up to that mark.
function flush_code() {
  if (ncode > 0) {
    # drop leading and trailing blank lines of the chunk
    s = 1; while (s <= ncode && code[s] ~ /^[ \t]*$/) s++
    e = ncode; while (e >= s && code[e] ~ /^[ \t]*$/) e--
    if (s <= e) { print "```c"; for (i = s; i <= e; i++) print code[i]; print "```"; print "" }
  }
  ncode = 0
}
BEGIN { prose = 0; ncode = 0 }
{
  line = $0
  if (!prose && line ~ /^[ \t]*\/\*\*/) {
    flush_code()
    prose = 1
    match(line, /^[ \t]*/); indent = RLENGTH
    sub(/^[ \t]*\/\*\*[ ]?/, "", line)
    if (line ~ /\*\/[ \t]*$/) { sub(/[ \t]*\*\/[ \t]*$/, "", line); if (line != "") print line; print ""; prose = 0; next }
    if (line != "") print line
    next
  }
  if (prose) {
    closing = (line ~ /\*\/[ \t]*$/)
    if (closing) sub(/[ \t]*\*\/[ \t]*$/, "", line)
    if (line ~ /^[ \t]*\*([ \t]|$)/) sub(/^[ \t]*\*[ \t]?/, "", line)
    else { k = 0; while (k < indent && substr(line, 1, 1) ~ /[ \t]/) { line = substr(line, 2); k++ } }
    if (!(closing && line ~ /^[ \t]*$/)) print line
    if (closing) { print ""; prose = 0 }
    next
  }
  if (line ~ /^[ \t]*NOTEBOOK_OUTPUT\(\);[ \t]*$/) { flush_code(); print "@@NOTEBOOK-OUTPUT@@"; print ""; next }
  code[++ncode] = line
}
END { flush_code() }
