/* The key table's readers and printers: the value given or the table's default for every read,
 * --help and the key reference from the same table, and the check that every option given is a
 * key of the table or of PETSc, hypre or SLEPc, before any work. */
#include "base/options.h"
#include <ctype.h>
#include <limits.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

/* The registered table (OptionsSetTable). */
static struct {
  const KeyInfo *keys;
  size_t         n;
  const char    *command, *manual;
} table;

void OptionsSetTable(const KeyInfo *keys, size_t n, const char *command, const char *manual)
{
  table.keys = keys, table.n = n, table.command = command, table.manual = manual;
}

static const char *const petsc_prefixes[] = {"help", "version", "options_", "log", "info", "malloc", "memory_", "on_error", "fp_trap", "start_in_debugger", "debugger", "stop_for_debugger", "no_signal_handler", "check_pointer", "objects_", "skip_petscrc", "petsc", "history", "error_output", "mpi", "use_gpu", "device", "viewer_", "vec_", "mat_", "pc_", "ksp_", "snes_", "ts_", "tao_", "dm_", "da_", "sf_", "is_", "mg_", "fieldsplit_", "newton_factored_ksp_", "hypre", "eps_", "st_", "bv_", "ds_", "rg_", "slepc", "draw", "nox", "saws", "sys", "vecscatter", "matload", "blas", "omp", "cuda", "hip", "kokkos", NULL};

static PetscBool IsPetscKey(const char *name)
{
  for (int i = 0; petsc_prefixes[i]; i++)
    if (!strncmp(name, petsc_prefixes[i], strlen(petsc_prefixes[i]))) return PETSC_TRUE;
  return PETSC_FALSE;
}

/* Match "shape12_radius" against "shape<N>_radius"; *num gets 12. */
static PetscBool MatchPattern(const char *pattern, const char *name, long *num)
{
  const char *p = strstr(pattern, "<N>");
  if (!p) return (PetscBool)!strcmp(pattern, name);
  size_t pre = (size_t)(p - pattern);
  if (strncmp(name, pattern, pre)) return PETSC_FALSE;
  const char *s = name + pre;
  if (!isdigit((unsigned char)*s)) return PETSC_FALSE;
  char *end;
  *num = strtol(s, &end, 10);
  return (PetscBool)!strcmp(end, p + 3);
}

static const KeyInfo *FindKey(const char *name, long *num)
{
  for (size_t i = 0; i < table.n; i++)
    if (MatchPattern(table.keys[i].name, name, num)) return &table.keys[i];
  return NULL;
}

static const char *const *Choices(const KeyInfo *k)
{
  return k->choices_of ? k->choices_of() : k->choices;
}

/* The key's entry for a read by its dashed name; the program's error if it has none. */
static PetscErrorCode Entry(MPI_Comm comm, const char *key, const KeyInfo **k, long *num)
{
  PetscFunctionBeginUser;
  *num = -1;
  PetscCheck(key[0] == '-' && (*k = FindKey(key + 1, num)), comm, PETSC_ERR_PLIB, "%s: not a key of the key table (commands/keys.c)", key);
  PetscFunctionReturn(PETSC_SUCCESS);
}

static const char *DefaultOf(const KeyInfo *k, long num);

/* The value of key "name" (its <N> replaced by num) as given, else its default. */
static const char *ValueOf(const char *name, long num, char *buf, size_t len)
{
  char           key[96], pat[96];
  const char    *p = strstr(name, "<N>");
  const KeyInfo *k;
  long           n = -1;
  PetscBool      flg = PETSC_FALSE;

  if (!strcmp(name, "command")) return table.command ? table.command : "";
  if (p) snprintf(key, sizeof key, "-%.*s%ld%s", (int)(p - name), name, num, p + 3);
  else snprintf(key, sizeof key, "-%s", name);
  if (PetscOptionsGetString(NULL, NULL, key, buf, len, &flg) || !flg) {
    snprintf(pat, sizeof pat, "%s", key + 1);
    k = FindKey(pat, &n);
    return k ? DefaultOf(k, n) : NULL;
  }
  return buf;
}

/* The default that holds: the first of k->by whose condition is met, else k->def. */
static const char *DefaultOf(const KeyInfo *k, long num)
{
  for (int i = 0; i < KEY_MAX_BY && k->by[i].when; i++) {
    char        other[64], buf[256];
    const char *eq = strchr(k->by[i].when, '='), *v;
    snprintf(other, sizeof other, "%.*s", (int)(eq - k->by[i].when), k->by[i].when);
    v = ValueOf(other, num, buf, sizeof buf);
    if (v && !strcmp(v, eq + 1)) return k->by[i].def;
  }
  return k->def;
}

PetscErrorCode OptGetString(MPI_Comm comm, const char *key, char *val, size_t len, PetscBool *set)
{
  const KeyInfo *k;
  long           num;
  PetscBool      flg = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(Entry(comm, key, &k, &num));
  PetscCall(PetscOptionsGetString(NULL, NULL, key, val, len, &flg));
  if (!flg) {
    const char *def = DefaultOf(k, num);
    PetscCall(PetscStrncpy(val, def ? def : "", len));
  }
  if (set) *set = flg;
  PetscFunctionReturn(PETSC_SUCCESS);
}

static PetscBool ParseReal(const char *s, PetscReal *v)
{
  char *end;
  errno    = 0;
  double d = strtod(s, &end);
  while (*end && isspace((unsigned char)*end)) end++;
  if (end == s || *end || errno == ERANGE || d != d) return PETSC_FALSE;
  *v = (PetscReal)d;
  return PETSC_TRUE;
}

/* A default that does not parse is the table's error, not the user's. */
#define VALUE_CHECK(ok, flg, ...) PetscCheck(ok, comm, (flg) ? PETSC_ERR_USER_INPUT : PETSC_ERR_PLIB, __VA_ARGS__)

PetscErrorCode OptGetReal(MPI_Comm comm, const char *key, PetscReal *val, PetscBool *set)
{
  char      buf[256];
  PetscBool flg = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(OptGetString(comm, key, buf, sizeof buf, &flg));
  *val = 0;
  if (flg || buf[0]) VALUE_CHECK(ParseReal(buf, val), flg, "%s: expected a number, got '%s'", key, buf);
  if (set) *set = flg;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptGetInt(MPI_Comm comm, const char *key, PetscInt *val, PetscBool *set)
{
  PetscReal r;
  PetscBool flg = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(OptGetReal(comm, key, &r, &flg));
  VALUE_CHECK(r == (PetscReal)(PetscInt)r, flg, "%s: expected an integer, got %g", key, (double)r);
  *val = (PetscInt)r;
  if (set) *set = flg;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptGetBool(MPI_Comm comm, const char *key, PetscBool *val, PetscBool *set)
{
  char      buf[64];
  PetscBool flg = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(OptGetString(comm, key, buf, sizeof buf, &flg));
  if (flg && !buf[0]) *val = PETSC_TRUE; /* a flag given without a value */
  else if (!strcmp(buf, "1") || !strcasecmp(buf, "true") || !strcasecmp(buf, "yes") || !strcasecmp(buf, "on")) *val = PETSC_TRUE;
  else if (!buf[0] || !strcmp(buf, "0") || !strcasecmp(buf, "false") || !strcasecmp(buf, "no") || !strcasecmp(buf, "off")) *val = PETSC_FALSE;
  else VALUE_CHECK(PETSC_FALSE, flg, "%s: expected true or false, got '%s'", key, buf);
  if (set) *set = flg;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptGetRealList(MPI_Comm comm, const char *key, PetscInt max, PetscReal *vals, PetscInt *count, PetscBool *set)
{
  char      buf[1024];
  PetscBool flg = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(OptGetString(comm, key, buf, sizeof buf, &flg));
  *count = 0;
  char *save = NULL;
  for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    PetscReal v;
    VALUE_CHECK(*count < max, flg, "%s: expected at most %" PetscInt_FMT " comma-separated numbers", key, max);
    VALUE_CHECK(ParseReal(tok, &v), flg, "%s: expected comma-separated numbers, got '%s'", key, tok);
    vals[(*count)++] = v;
  }
  if (set) *set = flg;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* "a|b|c" of a NULL-terminated list. */
static void JoinChoices(const char *const *c, char *buf, size_t len)
{
  buf[0] = 0;
  for (PetscInt i = 0; c && c[i]; i++) {
    size_t used = strlen(buf);
    snprintf(buf + used, len - used, "%s%s", i ? "|" : "", c[i]);
  }
}

PetscErrorCode OptGetChoice(MPI_Comm comm, const char *key, PetscInt *idx, PetscBool *set)
{
  const KeyInfo     *k;
  long               num;
  const char *const *c;
  char               buf[256], list[512];
  PetscBool          flg;

  PetscFunctionBeginUser;
  PetscCall(Entry(comm, key, &k, &num));
  c = Choices(k);
  PetscCheck(c, comm, PETSC_ERR_PLIB, "%s: the key table gives it no choices", key);
  PetscCall(OptGetString(comm, key, buf, sizeof buf, &flg));
  *idx = -1;
  if (set) *set = flg;
  if (!flg && !buf[0]) PetscFunctionReturn(PETSC_SUCCESS); /* none given, and no default: -1 */
  for (PetscInt i = 0; c[i]; i++)
    if (!strcmp(buf, c[i])) *idx = i;
  JoinChoices(c, list, sizeof list);
  VALUE_CHECK(*idx >= 0, flg, "%s: expected %s, got '%s'", key, list, buf);
  if (set) *set = flg;
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* What the value looks like: the key's arg, or its choices. */
static void ArgText(const KeyInfo *k, char *buf, size_t len)
{
  if (Choices(k)) JoinChoices(Choices(k), buf, len);
  else snprintf(buf, len, "%s", k->arg ? k->arg : "");
}

/* "80; stabilized: 1; newton: 1e4" */
static void DefaultText(const KeyInfo *k, char *buf, size_t len)
{
  snprintf(buf, len, "%s", k->shown ? k->shown : k->def ? (k->def[0] ? k->def : "none") : "none");
  for (int i = 0; i < KEY_MAX_BY && k->by[i].when; i++) {
    size_t used = strlen(buf);
    snprintf(buf + used, len - used, "; %s: %s", strchr(k->by[i].when, '=') + 1, k->by[i].def);
  }
}

static const char *const CommandNames[] = {"energy", "relax", "string", "forces"};

static void CommandsText(unsigned cmds, char *buf, size_t len)
{
  buf[0] = 0;
  if (cmds == CMD_ALL) {
    snprintf(buf, len, "every command");
    return;
  }
  for (int c = 0; c < 4; c++)
    if (cmds & (1u << c)) {
      size_t used = strlen(buf);
      snprintf(buf + used, len - used, "%s%s", used ? ", " : "", CommandNames[c]);
    }
}

static void KeyLine(const KeyInfo *k, char *line, size_t len)
{
  char lhs[128], arg[96], def[160];
  ArgText(k, arg, sizeof arg);
  DefaultText(k, def, sizeof def);
  snprintf(lhs, sizeof lhs, "-%s %s", k->name, arg);
  snprintf(line, len, "  %-30s %s [%s]", lhs, k->help, def);
}

PetscErrorCode OptionsPrintHelp(FILE *out, const char *usage)
{
  unsigned done = 0;

  PetscFunctionBeginUser;
  fputs(usage, out);
  fputs("\nkeys (default in brackets; vesicle --help KEY tells more; input/README.md has them all):\n", out);
  for (size_t i = 0; i < table.n; i++) {
    unsigned cmds = table.keys[i].cmds, bit = 1u << (cmds % 32);
    char     head[64];
    if (done & bit) continue;
    done |= bit;
    CommandsText(cmds, head, sizeof head);
    fprintf(out, "\n %s:\n", head);
    for (size_t j = i; j < table.n; j++) {
      char line[512];
      if (table.keys[j].cmds != cmds) continue;
      KeyLine(&table.keys[j], line, sizeof line);
      fprintf(out, "%s\n", line);
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

/* The reference's generated lines of one key. */
static void ReferenceHead(FILE *out, const KeyInfo *k)
{
  char arg[96], def[160], cmds[64];
  ArgText(k, arg, sizeof arg);
  DefaultText(k, def, sizeof def);
  CommandsText(k->cmds, cmds, sizeof cmds);
  fprintf(out, "### `-%s%s%s`\n%s; default: %s%s%s. %s.\n", k->name, arg[0] ? " " : "", arg, cmds, def, k->unit && k->unit[0] ? "; unit: " : "", k->unit && k->unit[0] ? k->unit : "", k->help);
}

PetscErrorCode OptionsPrintReference(FILE *out)
{
  PetscFunctionBeginUser;
  for (size_t i = 0; i < table.n; i++) ReferenceHead(out, &table.keys[i]);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptionsPrintKey(FILE *out, const char *key)
{
  long           num = -1;
  const KeyInfo *k   = FindKey(key[0] == '-' ? key + 1 : key, &num);
  char           head[160];

  PetscFunctionBeginUser;
  if (!k) {
    fprintf(stderr, "vesicle: error: --help %s: not a key (vesicle --help lists them)\n", key);
    PetscFunctionReturn(PETSC_ERR_USER_INPUT);
  }
  ReferenceHead(out, k);
  /* the hand-written part of the key's entry: from its heading to the next heading */
  snprintf(head, sizeof head, "### `-%s", k->name);
  const char *p = table.manual ? strstr(table.manual, head) : NULL;
  while (p && p[strlen(head)] != ' ' && p[strlen(head)] != '`') p = strstr(p + 1, head);
  if (!p) PetscFunctionReturn(PETSC_SUCCESS);
  p = strchr(p, '\n'), p = p ? strchr(p + 1, '\n') : NULL; /* past the generated two lines */
  if (!p) PetscFunctionReturn(PETSC_SUCCESS);
  while (*p == '\n') p++;
  const char *end = strstr(p, "\n### "), *sec = strstr(p, "\n## ");
  if (!end || (sec && sec < end)) end = sec;
  fprintf(out, "\n%.*s\n", (int)(end ? end - p : (long)strlen(p)), p);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptionsValidate(MPI_Comm comm)
{
  PetscInt N;
  char   **names, **values;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsLeftGet(NULL, &N, &names, &values));
  PetscErrorCode err = PETSC_SUCCESS;
  char           msg[512] = "";
  for (PetscInt i = 0; i < N && !err; i++) {
    long           num = -1;
    const KeyInfo *k   = FindKey(names[i], &num);
    if (!k) {
      if (IsPetscKey(names[i])) continue;
      snprintf(msg, sizeof msg, "-%s: unknown key (see vesicle --help for the keys)", names[i]);
      err = PETSC_ERR_USER_INPUT;
    } else if (k->arg && (!values[i] || !values[i][0])) {
      snprintf(msg, sizeof msg, "-%s: missing value, expected %s", names[i], k->arg);
      err = PETSC_ERR_USER_INPUT;
    } else if (num >= OPTIONS_MAX_N) {
      snprintf(msg, sizeof msg, "-%s: at most %d of each numbered object (0 to %d)", names[i], OPTIONS_MAX_N, OPTIONS_MAX_N - 1);
      err = PETSC_ERR_USER_INPUT;
    } else if (num >= 0 && !strstr(k->name, "<N>_type")) {
      /* a numbered key (shape<N>_radius, substrate<N>_center) needs its object's <N>_type */
      char      tkey[64];
      PetscBool has;
      int       plen = (int)(strstr(k->name, "<N>") - k->name);
      snprintf(tkey, sizeof tkey, "-%.*s%ld_type", plen, k->name, num);
      PetscCall(PetscOptionsHasName(NULL, NULL, tkey, &has));
      if (!has) {
        snprintf(msg, sizeof msg, "-%s: no %s is given for this %.*s", names[i], tkey, plen, k->name);
        err = PETSC_ERR_USER_INPUT;
      }
    }
  }
  PetscCall(PetscOptionsLeftRestore(NULL, &N, &names, &values));
  PetscCheck(!err, comm, PETSC_ERR_USER_INPUT, "%s", msg);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptionsRecord(MPI_Comm comm, char *given, size_t len)
{
  PetscInt n;
  char   **names, **values;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsLeftGet(NULL, &n, &names, &values));
  given[0] = 0;
  for (PetscInt i = 0; i < n; i++) {
    char line[1024];
    if (!strcmp(names[i], "out") || !strcmp(names[i], "restart") || !strncmp(names[i], "options_file", 12)) continue;
    const char    *v = values[i] ? values[i] : "";
    char           full[PATH_MAX];
    long           num;
    const KeyInfo *k = FindKey(names[i], &num);
    /* a FILE a key names, absolute when it is there: a run folder's options then read the same
     * from any directory (a restart from elsewhere) */
    if (k && k->arg && (!strcmp(k->arg, "FILE") || !strcmp(k->arg, "FILE.h5")) && v[0] && v[0] != '/' && !access(v, R_OK) && getcwd(full, sizeof full) && strlen(full) + strlen(v) + 2 <= sizeof full) {
      PetscCall(PetscStrlcat(full, "/", sizeof full));
      PetscCall(PetscStrlcat(full, v, sizeof full));
      v = full;
    }
    PetscCall(PetscSNPrintf(line, sizeof line, "-%s %s\n", names[i], v));
    PetscCall(PetscStrlcat(given, line, len));
  }
  PetscCall(PetscOptionsLeftRestore(NULL, &n, &names, &values));
  PetscCheck(strlen(given) < len - 1, comm, PETSC_ERR_USER_INPUT, "too many options to record in run.opts (%d bytes)", (int)len);
  PetscFunctionReturn(PETSC_SUCCESS);
}

