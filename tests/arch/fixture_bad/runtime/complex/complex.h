// Fixture: the runtime must not include compiler headers.
#include "ast/ast.h"
