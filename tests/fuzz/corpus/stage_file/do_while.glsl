float f(float h) {
    do { h *= 0.5; } while (h > 0.0);
    return h;
}
