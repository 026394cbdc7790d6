#!/usr/bin/env python3
"""An independent reference for common/rng.cc: MT19937-64 as the C++ standard defines it
([rand.eng.mers], [rand.predef]), the stream seed (FNV-1a + SplitMix64), and the Uniform01,
Gaussian (Marsaglia polar) and Index (Lemire) draws written from their definitions in Python's
exact integers and IEEE doubles. It checks the engine against the standard's one fixed value
(the 10000th output of a default-seeded mt19937_64 is 9981545732273789042) and prints the first
draws that tests/common/rng_test.cc pins. Run: python3 tests/common/rng_reference.py
"""
import math

MASK = (1 << 64) - 1


class MT19937_64:
    n, m, r = 312, 156, 31
    a = 0xB5026F5AA96619E9
    u, d = 29, 0x5555555555555555
    s, b = 17, 0x71D67FFFEDA60000
    t, c = 37, 0xFFF7EEE000000000
    l, f = 43, 6364136223846793005

    def __init__(self, seed=5489):
        self.x = [seed & MASK]
        for i in range(1, self.n):
            prev = self.x[-1]
            self.x.append((self.f * (prev ^ (prev >> 62)) + i) & MASK)
        self.i = self.n

    def __call__(self):
        if self.i >= self.n:
            upper, lower = MASK ^ ((1 << self.r) - 1), (1 << self.r) - 1
            for k in range(self.n):
                y = (self.x[k] & upper) | (self.x[(k + 1) % self.n] & lower)
                self.x[k] = self.x[(k + self.m) % self.n] ^ (y >> 1) ^ (self.a if y & 1 else 0)
            self.i = 0
        z = self.x[self.i]
        self.i += 1
        z ^= (z >> self.u) & self.d
        z ^= (z << self.s) & self.b
        z ^= (z << self.t) & self.c
        z ^= z >> self.l
        return z & MASK


def mix_bits(x):
    x = (x + 0x9E3779B97F4A7C15) & MASK
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & MASK
    return x ^ (x >> 31)


def derive_seed(seed, stream):
    h = 0xCBF29CE484222325
    for ch in stream.encode():
        h = ((h ^ ch) * 0x100000001B3) & MASK
    return mix_bits(mix_bits(seed) ^ h)


class Rng:
    def __init__(self, seed, stream=None):
        self.e = MT19937_64(seed if stream is None else derive_seed(seed, stream))
        self.spare = None

    def uniform01(self):
        return (self.e() >> 11) * 2.0**-53

    def uniform(self, lo, hi):
        return lo + (hi - lo) * self.uniform01()

    def gaussian(self):
        if self.spare is not None:
            g, self.spare = self.spare, None
            return g
        while True:
            u = 2.0 * self.uniform01() - 1.0
            v = 2.0 * self.uniform01() - 1.0
            s = u * u + v * v
            if 0.0 < s < 1.0:
                break
        f = math.sqrt(-2.0 * math.log(s) / s)
        self.spare = v * f
        return u * f

    def index(self, n):
        m = self.e() * n
        if (m & MASK) < n:
            threshold = (2**64 - n) % n
            while (m & MASK) < threshold:
                m = self.e() * n
        return m >> 64


if __name__ == "__main__":
    e = MT19937_64()
    for _ in range(9999):
        e()
    assert e() == 9981545732273789042, "MT19937-64 does not match the standard"
    print("mt19937_64() 10000th output: 9981545732273789042 (as [rand.predef] requires)")
    r = MT19937_64(42)
    print("mt19937_64(42) raw:", [r() for _ in range(3)])
    print("DeriveSeed(42, 'joint_noise') =", derive_seed(42, "joint_noise"))
    g = Rng(42)
    print("Rng(42).Gaussian():", [repr(g.gaussian()) for _ in range(5)])
    u = Rng(42)
    print("Rng(42).Uniform(-2, 3):", [repr(u.uniform(-2.0, 3.0)) for _ in range(3)])
    i = Rng(42)
    print("Rng(42).Index(10):", [i.index(10) for _ in range(8)])
    big = Rng(42)
    print("Rng(42).Index(3 * 2^62):", [big.index(3 << 62) for _ in range(4)])
    s = Rng(42, "joint_noise")
    print("Rng(42, 'joint_noise').Gaussian():", [repr(s.gaussian()) for _ in range(3)])
    s = Rng(7, "variation")
    print("Rng(7, 'variation').Uniform01():", [repr(s.uniform01()) for _ in range(3)])
    sh = Rng(42)
    order = list(range(10))
    for k in range(10, 1, -1):
        j = sh.index(k)
        order[k - 1], order[j] = order[j], order[k - 1]
    print("Shuffle(0..9, Rng(42)):", order)
