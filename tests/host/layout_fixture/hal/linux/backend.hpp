#pragma once
#include "hal/hal.hpp"
int backend();
