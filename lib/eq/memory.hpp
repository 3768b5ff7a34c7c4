#pragma once
// How the tools ask the C library to keep memory between frames.
//
// A frame stream allocates and frees the same few buffers of one frame's size for every frame
// (the decoded image, the orbit's elements, the encoded output). glibc serves blocks of more
// than 128 KiB (a 224x224 RGB image is 147 KiB) with mmap and unmaps them when they are freed,
// so every frame faults its buffers in again, page by page; on these virtual machines a page
// fault costs about 35 us. Measured with hyperfine on 1,000 224x224 RGB PAM frames (eq-canon,
// C4, one thread): 359 ms, 155 ms of it in the kernel, against 145 ms with the thresholds below.
//
// keep_freed_memory() raises glibc's mmap threshold to 32 MiB and its trim threshold to 256 MiB:
// freed frame buffers stay in the heap and are reused by the next frame. The resident memory is
// then the largest working set seen, still flat over a stream of any length. Elsewhere than on
// glibc it does nothing.

namespace eq {

void keep_freed_memory();

}  // namespace eq
