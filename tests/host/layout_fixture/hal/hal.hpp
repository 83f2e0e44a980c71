#pragma once
// inject here
int hal_value();
