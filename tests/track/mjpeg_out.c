/*
 * zt-mjpeg-out DEVICE WIDTHxHEIGHT FPS SECONDS FILE.jpg...: plays JPEG files
 * as an MJPEG camera would deliver them, into the output side of a V4L2
 * loopback device (v4l2loopback): the output format set to MJPG at the size,
 * then one write() per frame, each of exactly one file's bytes, FPS frames a
 * second in turn over the files, for SECONDS (or until SIGTERM). The VM
 * bench's MJPEG hook (tests/vm/guest.d/mjpeg.sh) reads them back through the
 * loopback's capture node with zynqtag-track.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static volatile sig_atomic_t stop;
static void on_term(int sig) {
    (void)sig;
    stop = 1;
}

struct jpeg {
    unsigned char* data;
    size_t len;
};

static int load(const char* path, struct jpeg* j) {
    FILE* f = fopen(path, "rb");
    struct stat st;
    if (!f || fstat(fileno(f), &st) != 0 || st.st_size < 4) {
        fprintf(stderr, "zt-mjpeg-out: %s: %s\n", path, f ? "empty" : strerror(errno));
        if (f)
            fclose(f);
        return -1;
    }
    j->len = (size_t)st.st_size;
    j->data = malloc(j->len);
    const size_t got = j->data ? fread(j->data, 1, j->len, f) : 0;
    fclose(f);
    if (got != j->len || j->data[0] != 0xFF || j->data[1] != 0xD8) {
        fprintf(stderr, "zt-mjpeg-out: %s: not a JPEG file\n", path);
        return -1;
    }
    return 0;
}

int main(int argc, char** argv) {
    if (argc < 6) {
        fprintf(stderr, "usage: zt-mjpeg-out DEVICE WIDTHxHEIGHT FPS SECONDS FILE.jpg...\n");
        return 2;
    }
    unsigned w = 0, h = 0;
    const double fps = atof(argv[3]), seconds = atof(argv[4]);
    if (sscanf(argv[2], "%ux%u", &w, &h) != 2 || !w || !h || !(fps > 0) || !(seconds > 0)) {
        fprintf(stderr, "zt-mjpeg-out: bad size '%s', rate '%s' or duration '%s'\n", argv[2],
                argv[3], argv[4]);
        return 2;
    }
    const int n = argc - 5;
    struct jpeg* files = calloc((size_t)n, sizeof *files);
    size_t biggest = 0;
    for (int i = 0; i < n; i++) {
        if (!files || load(argv[5 + i], &files[i]) != 0)
            return 1;
        if (files[i].len > biggest)
            biggest = files[i].len;
    }
    const int fd = open(argv[1], O_RDWR);
    if (fd < 0) {
        fprintf(stderr, "zt-mjpeg-out: %s: %s\n", argv[1], strerror(errno));
        return 1;
    }
    struct v4l2_format fmt;
    memset(&fmt, 0, sizeof fmt);
    fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    fmt.fmt.pix.width = w;
    fmt.fmt.pix.height = h;
    fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_MJPEG;
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    fmt.fmt.pix.sizeimage = (uint32_t)biggest;
    if (ioctl(fd, VIDIOC_S_FMT, &fmt) != 0) {
        fprintf(stderr, "zt-mjpeg-out: %s: VIDIOC_S_FMT MJPG %ux%u: %s\n", argv[1], w, h,
                strerror(errno));
        return 1;
    }
    if (fmt.fmt.pix.pixelformat != V4L2_PIX_FMT_MJPEG || fmt.fmt.pix.width != w ||
        fmt.fmt.pix.height != h || fmt.fmt.pix.sizeimage < biggest) {
        fprintf(
            stderr,
            "zt-mjpeg-out: %s: the device took %ux%u, sizeimage %u, not MJPG %ux%u of %zu bytes\n",
            argv[1], fmt.fmt.pix.width, fmt.fmt.pix.height, fmt.fmt.pix.sizeimage, w, h, biggest);
        return 1;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_term;
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);
    const long period_ns = (long)(1e9 / fps);
    const long frames = (long)(seconds * fps);
    struct timespec next;
    clock_gettime(CLOCK_MONOTONIC, &next);
    long k = 0;
    for (; k < frames && !stop; k++) {
        const struct jpeg* j = &files[k % n];
        const ssize_t r = write(fd, j->data, j->len);
        if (r != (ssize_t)j->len) {
            fprintf(stderr, "zt-mjpeg-out: %s: write of frame %ld: %s\n", argv[1], k,
                    r < 0 ? strerror(errno) : "short");
            return 1;
        }
        next.tv_nsec += period_ns;
        while (next.tv_nsec >= 1000000000L) {
            next.tv_nsec -= 1000000000L;
            next.tv_sec++;
        }
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL) == EINTR && !stop)
            ;
    }
    printf("zt-mjpeg-out: %ld frames written to %s\n", k, argv[1]);
    close(fd);
    return 0;
}
