// Forwards to core/parallel_for.h, the project's one parallel loop, for the files that still
// include this path (landmark stages, playback skinning: edited on other branches just now).
// New code includes core/parallel_for.h.
#pragma once

#include "core/parallel_for.h"
