#pragma once
#include "hal/linux/backend.hpp"
int sim();
