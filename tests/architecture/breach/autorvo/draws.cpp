// Fixture for scripts/check_layers (never compiled): a method including a GL header.
#include <GL/gl.h>
