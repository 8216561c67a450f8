/* The checks stdio leaves to the caller: a buffered fputs "succeeds" on a full disk, and only the
 * flush or the close reports ENOSPC. */
#include "base/text_file.h"
#include <errno.h>
#include <string.h>

int TextFileAppend(FILE *fp, const char *text)
{
  errno = 0;
  if (fputs(text, fp) == EOF || fflush(fp)) return errno ? errno : EIO;
  return 0;
}

int TextFileWrite(const char *path, const char *text)
{
  char  tmp[4096 + 8];
  FILE *fp;
  int   err;

  if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) return ENAMETOOLONG;
  errno = 0;
  if (!(fp = fopen(tmp, "w"))) return errno ? errno : EIO;
  err = TextFileAppend(fp, text);
  if (fclose(fp) && !err) err = errno ? errno : EIO;
  if (!err && rename(tmp, path)) err = errno ? errno : EIO;
  if (err) (void)remove(tmp);
  return err;
}
