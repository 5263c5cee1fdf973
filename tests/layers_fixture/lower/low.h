// Fixture: the lower layer including the upper one, which it does not link.
#pragma once

#include "upper/up.h"
