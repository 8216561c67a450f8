/* Text files written whole or not at all: to a temporary name, every write checked, then renamed,
 * so a full disk never leaves a truncated summary, log or XDMF file in place. */
#pragma once
#include <stdio.h>

/* Write text to path through path.tmp; 0, or the errno of the first failure (path.tmp removed). */
int TextFileWrite(const char *path, const char *text);
/* fputs and fflush of an open stream; 0 or errno (a full disk shows at the flush). */
int TextFileAppend(FILE *fp, const char *text);
