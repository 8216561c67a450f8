/* The tests' one-line checks: "ok"/"FAIL" and a measured figure per line, then the closing
 * "N passed, N failed" that ctest's log and CI read. One counter pair per test program. */
#pragma once
#include <petscsys.h>
#include <stdarg.h>
#include <stdio.h>

typedef struct {
  int passed, failed;
} CheckCount;

static inline void CheckLine(CheckCount *c, PetscBool ok, const char *fmt, ...)
{
  va_list ap;
  char    line[1024];
  va_start(ap, fmt);
  vsnprintf(line, sizeof line, fmt, ap);
  va_end(ap);
  if (ok) c->passed++;
  else c->failed++;
  PetscPrintf(PETSC_COMM_WORLD, "%s %s\n", ok ? "ok  " : "FAIL", line);
}
