#pragma once
#include "hal/hal.hpp"
int high();
