#pragma once
int open_board();
