// Fixture: the AST must not include sema (a stage above it) or ANTLR.
#include "sema/sema.h"
#include <antlr4-runtime.h>
