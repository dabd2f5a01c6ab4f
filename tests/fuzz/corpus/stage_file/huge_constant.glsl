#define BIG 100000000
float f() {
    float s = 0.0;
    for (int i = 0; i < BIG; ++i) s += 1.0;
    return s;
}
