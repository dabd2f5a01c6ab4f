float f() {
    float s = 0.0;
    for (int i = 0; i < 16; ++i) { s += 1.0; i = 0; }
    return s;
}
