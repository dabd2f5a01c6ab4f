float f(int n) {
    float s = 0.0;
    for (int i = 0; i < RELIEF_TEST_CAP; ++i) {
        if (i >= n) break;
        s += 1.0;
    }
    for (int k = 1; k <= RELIEF_TEST_STEPS; k += 2) s *= 0.5;
    return s;
}
