#pragma once
int tool();
