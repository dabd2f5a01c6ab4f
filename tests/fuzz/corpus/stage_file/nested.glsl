float f() {
    float s = 0.0;
    for (int i = 0; i < 4096; ++i)
        for (int j = 0; j < 1024; ++j) s += 1.0;
    return s;
}
