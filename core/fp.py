"""Floating-point semantics of the compiled step kernel.

``CONTRACT`` is the ``fastmath`` option of every Numba function of the step (the kernel
template, ``kernel_static``, the rigid-body, motion and triangle helpers, the generated law
dispatch, and so the laws and damage sets inlined into it). It allows LLVM to fuse a multiply
and a following add into one fused multiply-add (FMA) instruction and nothing else: no
reassociation, no reciprocal approximations, NaN and infinity keep their meaning (the
kernel's finiteness checks rely on that).

Why: the per-body and per-contact work is latency-bound chains of products and sums (the
drift's quaternion update, the lever arms and relative velocities of a contact). An FMA
rounds once where a multiply and an add round twice, and halves the chain's length: the
settling-box kernel runs 12-15 % faster (docs/performance.md, session 11).

What it changes: results differ from unfused arithmetic at rounding level (one rounding
fewer per fused pair). They stay deterministic: the same compiled kernel gives the same bits
for the same inputs, on any thread count. Numba compiles for the host CPU, so a CPU
without FMA instructions computes unfused (and so differs from one with them, as it may in
its libm).

Numba lets a function compiled while a caller is being compiled inherit the caller's
``fastmath`` unless it sets its own, so a helper first compiled from inside the kernel (and
cached so) is the fused version when called from Python too.
"""

CONTRACT = {"contract"}
