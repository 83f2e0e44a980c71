#pragma once
int peer();
