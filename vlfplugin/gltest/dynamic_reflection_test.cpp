// Reflections of dynamic objects (dynamic_reflection.h) and the per-object switch.
#include "vlfplugin/gltest/dynamic_test_util.h"
