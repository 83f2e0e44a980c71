// Included by firmware/high only: its own includes are seen only in higher translation units.
#pragma once
#include "firmware/low/low.hpp"
// inject here
