/*
 * zt-udp-recv PORT FILE SECONDS: receives UDP datagrams on 127.0.0.1:PORT for
 * SECONDS (or until SIGTERM) and writes each to FILE as a record: length
 * (u32 LE), the receive time (CLOCK_MONOTONIC, u64 LE microseconds), the
 * bytes. The VM bench's zynqtag-track hook brings the file back to the host,
 * where node-mavlink decodes it (tests/track/check_mavlink.cjs --mode vm).
 */
#define _POSIX_C_SOURCE 200809L
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

static volatile sig_atomic_t stop;
static void on_term(int sig) {
    (void)sig;
    stop = 1;
}

static uint64_t now_us(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

int main(int argc, char** argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: zt-udp-recv PORT FILE SECONDS\n");
        return 2;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_term;
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)atoi(argv[1]));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd < 0 || bind(fd, (struct sockaddr*)&a, sizeof a) != 0) {
        perror("zt-udp-recv: bind");
        return 1;
    }
    FILE* out = fopen(argv[2], "wb");
    if (!out) {
        perror(argv[2]);
        return 1;
    }
    const uint64_t end = now_us() + (uint64_t)(atof(argv[3]) * 1e6);
    unsigned long n = 0;
    fprintf(stderr, "zt-udp-recv: listening on 127.0.0.1:%s\n", argv[1]);
    while (!stop && now_us() < end) {
        struct pollfd p = {fd, POLLIN, 0};
        if (poll(&p, 1, 100) <= 0)
            continue;
        uint8_t buf[2048];
        const ssize_t r = recv(fd, buf, sizeof buf, 0);
        if (r <= 0)
            continue;
        const uint64_t t = now_us();
        uint8_t head[12];
        for (int i = 0; i < 4; i++)
            head[i] = (uint8_t)((uint32_t)r >> (8 * i));
        for (int i = 0; i < 8; i++)
            head[4 + i] = (uint8_t)(t >> (8 * i));
        fwrite(head, 1, sizeof head, out);
        fwrite(buf, 1, (size_t)r, out);
        fflush(out);
        n++;
    }
    fclose(out);
    fprintf(stderr, "zt-udp-recv: %lu datagrams\n", n);
    return 0;
}
