#define FOREVER for (;;)
float f() { FOREVER { } return 0.0; }
