/* The program's key table (base/options.h's KeyInfo), registered by main before any key is read. */
#pragma once
#include "base/options.h"

extern const KeyInfo VesicleKeys[];
extern const size_t  VesicleKeyCount;

/* The key reference, input/README.md, built into the program (--help KEY prints a key's entry). */
extern const char VesicleManual[];
