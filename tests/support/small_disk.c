/* A small file system, emulated for one process and one directory: loaded with LD_PRELOAD,
 * it lets the regular files in $SMALL_DISK_DIR hold at most $SMALL_DISK_BYTES bytes in all. A
 * write that would take them past that writes what fits, and the next fails with ENOSPC, as
 * on a full disk; shrinking or removing a file there gives its space back. Used by
 * tests/disk_full.rs where mounting a real small tmpfs needs root. Covers the calls that
 * write file data: write, pwrite, pwrite64, writev (HDF5's sec2 driver, Rust's std). */
#define _GNU_SOURCE
#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

/* Bytes the regular files directly in `dir` hold. */
static long long used_in(const char *dir) {
    DIR *d = opendir(dir);
    if (!d) return 0;
    long long sum = 0;
    struct dirent *e;
    char path[PATH_MAX];
    struct stat st;
    while ((e = readdir(d))) {
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        if (stat(path, &st) == 0 && S_ISREG(st.st_mode)) sum += st.st_size;
    }
    closedir(d);
    return sum;
}

/* How many of `count` bytes at `offset` of `fd` fit, or -1 with errno = ENOSPC if none do;
 * `count` for a file outside the directory. */
static ssize_t fits(int fd, off_t offset, size_t count) {
    const char *dir = getenv("SMALL_DISK_DIR");
    const char *cap = getenv("SMALL_DISK_BYTES");
    if (!dir || !cap || count == 0) return (ssize_t)count;
    char link[64], path[PATH_MAX];
    snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
    ssize_t n = readlink(link, path, sizeof path - 1);
    if (n < 0) return (ssize_t)count;
    path[n] = 0;
    size_t len = strlen(dir);
    if (strncmp(path, dir, len) != 0 || path[len] != '/' || strchr(path + len + 1, '/'))
        return (ssize_t)count;
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) return (ssize_t)count;
    long long size = st.st_size, end = (long long)offset + (long long)count;
    long long grow = end > size ? end - size : 0;
    long long room = atoll(cap) - used_in(dir);
    if (room < 0) room = 0;
    if (grow <= room) return (ssize_t)count;
    long long ok = size + room - (long long)offset;
    if (ok <= 0) {
        errno = ENOSPC;
        return -1;
    }
    return (ssize_t)ok;
}

ssize_t write(int fd, const void *buf, size_t count) {
    static ssize_t (*real)(int, const void *, size_t);
    if (!real) real = dlsym(RTLD_NEXT, "write");
    off_t at = lseek(fd, 0, SEEK_CUR);
    ssize_t n = at < 0 ? (ssize_t)count : fits(fd, at, count);
    return n < 0 ? -1 : real(fd, buf, (size_t)n);
}

ssize_t pwrite(int fd, const void *buf, size_t count, off_t offset) {
    static ssize_t (*real)(int, const void *, size_t, off_t);
    if (!real) real = dlsym(RTLD_NEXT, "pwrite");
    ssize_t n = fits(fd, offset, count);
    return n < 0 ? -1 : real(fd, buf, (size_t)n, offset);
}

ssize_t pwrite64(int fd, const void *buf, size_t count, off_t offset) {
    static ssize_t (*real)(int, const void *, size_t, off_t);
    if (!real) real = dlsym(RTLD_NEXT, "pwrite64");
    ssize_t n = fits(fd, offset, count);
    return n < 0 ? -1 : real(fd, buf, (size_t)n, offset);
}

ssize_t writev(int fd, const struct iovec *iov, int iovcnt) {
    static ssize_t (*real)(int, const struct iovec *, int);
    if (!real) real = dlsym(RTLD_NEXT, "writev");
    size_t total = 0;
    for (int i = 0; i < iovcnt; i++) total += iov[i].iov_len;
    off_t at = lseek(fd, 0, SEEK_CUR);
    ssize_t n = at < 0 ? (ssize_t)total : fits(fd, at, total);
    if (n < 0) return -1;
    if ((size_t)n == total) return real(fd, iov, iovcnt);
    /* Only part fits: write that part of the first buffers. */
    ssize_t done = 0;
    for (int i = 0; i < iovcnt && done < n; i++) {
        size_t part = iov[i].iov_len;
        if ((ssize_t)part > n - done) part = (size_t)(n - done);
        ssize_t w = write(fd, iov[i].iov_base, part);
        if (w < 0) return done > 0 ? done : -1;
        done += w;
        if ((size_t)w < part) break;
    }
    return done;
}
