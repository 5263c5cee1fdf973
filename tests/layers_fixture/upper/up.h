// Fixture: the upper layer including the lower one, which it links.
#pragma once

#include "lower/low.h"
