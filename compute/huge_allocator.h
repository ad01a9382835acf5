// Forwards to core/huge_pages.h (HugeVector, AdviseHugePages) for the landmark stages, which
// still include this path (edited on another branch just now). New code includes core/huge_pages.h.
#pragma once

#include "core/huge_pages.h"
