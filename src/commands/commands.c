/* The command table: what main dispatches to and what --help lists. */
#include "commands/commands.h"
#include <stdio.h>
#include <string.h>

const Command VesicleCommands[] = {
  {"energy", CommandEnergy, "E_B, E_G, E, A, V and the reduced volume v of the initial field"},
  {"relax", CommandRelax, "the constrained relaxation of the initial field to a stationary state (-out DIR)"},
  {"string", CommandString, "the minimal energy path between two states: saddle, barriers, forces (-out DIR)"},
  {"forces", CommandForces, "the force field that holds a field in equilibrium, and its neck (-out DIR)"},
  {NULL, NULL, NULL},
};

const Command *CommandFind(const char *name)
{
  for (const Command *c = VesicleCommands; c->name; c++)
    if (!strcmp(c->name, name)) return c;
  return NULL;
}

void CommandsUsage(char *buf, size_t len)
{
  size_t used = (size_t)snprintf(buf, len, "usage: vesicle COMMAND [-options_file FILE] [-key value ...]\n       vesicle --help [KEY]\n\ncommands:\n");
  for (const Command *c = VesicleCommands; c->name && used < len; c++) used += (size_t)snprintf(buf + used, len - used, "  %-8s %s\n", c->name, c->about);
  if (used < len)
    snprintf(buf + used, len - used, "\nLengths are in eps, energies in 8 pi k. Every key can be given in a scene file (input/*.opts)\nand overridden on the command line; PETSc's options (-log_view, -ksp_monitor, ...) pass through.\n");
}
