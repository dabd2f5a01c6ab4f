float f(float h) {
    while (h >= -1.0) h -= 0.001;
    return h;
}
