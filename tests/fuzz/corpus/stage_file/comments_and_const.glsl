/* for (;;) in a comment */ // while (true)
const int N = 8;
float f() { float s = 0.0; for (int i = 0; i < N; i++) s += 1.0; return s; }
