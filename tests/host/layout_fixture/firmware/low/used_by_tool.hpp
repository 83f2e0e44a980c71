// Included by tools/ only: no translation unit of the layers compiles it.
#pragma once
#include "firmware/low/low.hpp"
// inject here
