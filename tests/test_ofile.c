/* tests/test_ofile.c -- atomic output files: the old file survives every failure before the
 * commit (full file system, file-size limit, a process killed mid-write), the temporary never
 * lingers after a commit or a discard, output-is-input detection, standard-output errors. */
#include "testutil.h"

#include <dirent.h>
#include <fcntl.h>
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "vmm/host/ofile.h"

/* One fresh directory per test (vmm_test_tmpdir makes a new one at each call). */
static const char *fresh_dir(void)
{
    static char d[64];
    snprintf(d, sizeof d, "%s", vmm_test_tmpdir());
    return d;
}

static char *slurp(const char *path)
{
    static char buf[1 << 16];
    FILE *f = fopen(path, "rb");
    size_t n;
    if (!f) return NULL;
    n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

/* Number of entries of dir other than . and .. */
static int count_entries(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int n = 0;
    assert_non_null(d);
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
    closedir(d);
    return n;
}

static void write_big(FILE *f, size_t bytes)
{
    static const char line[] = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef\n";
    size_t i;
    for (i = 0; i < bytes / (sizeof line - 1); i++) fputs(line, f);
}

static void test_commit_replaces_and_leaves_no_temporary(void **state)
{
    char path[512];
    vmm_ofile o;
    vmm_err err;
    const char *dir = fresh_dir();
    (void)state;
    snprintf(path, sizeof path, "%s/out.txt", dir);
    assert_int_equal(vmm_test_write(path, "old\n"), 0);
    assert_int_equal(vmm_ofile_open(&o, path, &err), 0);
    fputs("new contents\n", o.f);
    /* before the commit the destination still holds the old file */
    assert_string_equal(slurp(path), "old\n");
    assert_int_equal(vmm_ofile_commit(&o, &err), 0);
    assert_string_equal(slurp(path), "new contents\n");
    assert_int_equal(count_entries(dir), 1);
}

static void test_discard_keeps_old_file(void **state)
{
    char path[512];
    vmm_ofile o;
    vmm_err err;
    const char *dir = fresh_dir();
    (void)state;
    snprintf(path, sizeof path, "%s/keep.txt", dir);
    assert_int_equal(vmm_test_write(path, "precious\n"), 0);
    assert_int_equal(vmm_ofile_open(&o, path, &err), 0);
    fputs("half", o.f);
    vmm_ofile_discard(&o);
    assert_string_equal(slurp(path), "precious\n");
    assert_int_equal(count_entries(dir), 1);
}

static void test_missing_directory_and_directory_target(void **state)
{
    char path[512];
    vmm_ofile o;
    vmm_err err;
    const char *dir = fresh_dir();
    (void)state;
    snprintf(path, sizeof path, "%s/no/such/dir/x.csv", dir);
    assert_int_equal(vmm_ofile_open(&o, path, &err), -1);
    assert_non_null(strstr(err.msg, "cannot create"));
    assert_non_null(strstr(err.msg, "x.csv"));
    assert_int_equal(vmm_ofile_open(&o, dir, &err), -1);
    assert_non_null(strstr(err.msg, "directory"));
}

/* A write beyond RLIMIT_FSIZE fails with EFBIG in a child: the commit reports it and the old
 * file is intact (the same path a full disk takes: fwrite/fflush fail). */
static void test_write_error_file_size_limit_keeps_old_file(void **state)
{
    char path[512];
    pid_t pid;
    int status;
    const char *dir = fresh_dir();
    (void)state;
    snprintf(path, sizeof path, "%s/limited.csv", dir);
    assert_int_equal(vmm_test_write(path, "valid old run\n"), 0);
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        struct rlimit rl = {4096, 4096};
        vmm_ofile o;
        vmm_err err;
        signal(SIGXFSZ, SIG_IGN);
        setrlimit(RLIMIT_FSIZE, &rl);
        if (vmm_ofile_open(&o, path, &err)) _exit(3);
        write_big(o.f, 1 << 16);
        if (vmm_ofile_commit(&o, &err) == 0) _exit(4);
        if (!strstr(err.msg, "write error") || !strstr(err.msg, "limited.csv")) _exit(5);
        _exit(0);
    }
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    assert_string_equal(slurp(path), "valid old run\n");
    assert_int_equal(count_entries(dir), 1);
}

/* ENOSPC on a real full file system: a 64 KiB tmpfs (needs root and mount; said when skipped). */
static void test_enospc_tmpfs_keeps_old_file(void **state)
{
    char mnt[512], path[600];
    vmm_ofile o;
    vmm_err err;
    const char *dir = fresh_dir();
    (void)state;
    snprintf(mnt, sizeof mnt, "%s/small", dir);
    assert_int_equal(mkdir(mnt, 0700), 0);
    if (mount("tmpfs", mnt, "tmpfs", 0, "size=64k") != 0) {
        fprintf(stderr, "test_ofile: ENOSPC on tmpfs skipped: mount: %s (not root?)\n", strerror(errno));
        rmdir(mnt);
        skip();
    }
    snprintf(path, sizeof path, "%s/run.csv", mnt);
    assert_int_equal(vmm_test_write(path, "valid old run\n"), 0);
    assert_int_equal(vmm_ofile_open(&o, path, &err), 0);
    write_big(o.f, 1 << 18);
    assert_int_equal(vmm_ofile_commit(&o, &err), -1);
    assert_non_null(strstr(err.msg, "No space left"));
    assert_string_equal(slurp(path), "valid old run\n");
    assert_int_equal(count_entries(mnt), 1);
    assert_int_equal(umount(mnt), 0);
    rmdir(mnt);
}

/* kill -9 in the middle of writing: the destination keeps the old contents. */
static void test_killed_mid_write_keeps_old_file(void **state)
{
    char path[512];
    pid_t pid;
    int status, fds[2];
    char c;
    const char *dir = fresh_dir();
    (void)state;
    snprintf(path, sizeof path, "%s/killed.csv", dir);
    assert_int_equal(vmm_test_write(path, "old\n"), 0);
    assert_int_equal(pipe(fds), 0);
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        vmm_ofile o;
        vmm_err err;
        close(fds[0]);
        if (vmm_ofile_open(&o, path, &err)) _exit(3);
        write_big(o.f, 1 << 20);
        fflush(o.f);
        if (write(fds[1], "w", 1) != 1) _exit(4);
        for (;;) pause();
    }
    close(fds[1]);
    assert_int_equal(read(fds[0], &c, 1), 1);
    kill(pid, SIGKILL);
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFSIGNALED(status));
    close(fds[0]);
    assert_string_equal(slurp(path), "old\n");
}

static void test_pair_commits_both_or_neither(void **state)
{
    char p[512], c[512];
    vmm_ofile a, b;
    vmm_err err;
    const char *dir = fresh_dir();
    (void)state;
    snprintf(p, sizeof p, "%s/m.params", dir);
    snprintf(c, sizeof c, "%s/m.params.cov", dir);
    assert_int_equal(vmm_test_write(p, "old params\n"), 0);
    assert_int_equal(vmm_test_write(c, "old cov\n"), 0);
    assert_int_equal(vmm_ofile_open(&a, p, &err), 0);
    assert_int_equal(vmm_ofile_open(&b, c, &err), 0);
    fputs("new params\n", a.f);
    fputs("new cov\n", b.f);
    clearerr(b.f);
    /* a failing second file: make b's stream report an error */
    fclose(b.f);
    b.f = fopen("/dev/null", "r");
    fputs("x", b.f);
    assert_int_equal(vmm_ofile_commit_pair(&a, &b, &err), -1);
    assert_string_equal(slurp(p), "old params\n");
    assert_string_equal(slurp(c), "old cov\n");
    assert_int_equal(vmm_ofile_open(&a, p, &err), 0);
    assert_int_equal(vmm_ofile_open(&b, c, &err), 0);
    fputs("new params\n", a.f);
    fputs("new cov\n", b.f);
    assert_int_equal(vmm_ofile_commit_pair(&a, &b, &err), 0);
    assert_string_equal(slurp(p), "new params\n");
    assert_string_equal(slurp(c), "new cov\n");
    assert_int_equal(count_entries(dir), 2);
}

static void test_output_equal_to_input_is_refused(void **state)
{
    char a[512], l[512], other[512];
    const char *in[2];
    vmm_err err;
    const char *dir = fresh_dir();
    (void)state;
    snprintf(a, sizeof a, "%s/in.csv", dir);
    snprintf(l, sizeof l, "%s/link.csv", dir);
    snprintf(other, sizeof other, "%s/./in.csv", dir);
    assert_int_equal(vmm_test_write(a, "x\n"), 0);
    assert_int_equal(link(a, l), 0);
    in[0] = NULL;
    in[1] = a;
    assert_int_equal(vmm_check_output_not_input(other, in, 2, &err), -1);
    assert_non_null(strstr(err.msg, "output is also an input"));
    assert_int_equal(vmm_check_output_not_input(l, in, 2, &err), -1);
    assert_int_equal(vmm_path_same_file("-", "-"), 0);
    snprintf(other, sizeof other, "%s/new.csv", dir);
    assert_int_equal(vmm_check_output_not_input(other, in, 2, &err), 0);
}

/* Standard output on /dev/full: the check reports the lost output. */
static void test_stdout_dev_full_is_an_error(void **state)
{
    pid_t pid;
    int status;
    (void)state;
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        vmm_err err;
        vmm_ofile o;
        int fd = open("/dev/full", O_WRONLY);
        if (fd < 0 || dup2(fd, 1) < 0) _exit(3);
        if (vmm_ofile_open(&o, "-", &err)) _exit(4);
        fputs("lost\n", o.f);
        if (vmm_ofile_commit(&o, &err) == 0) _exit(5);
        if (!strstr(err.msg, "standard output")) _exit(6);
        _exit(0);
    }
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
}

/* 1 when path is a character device (stat follows links). */
static int is_chr(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISCHR(st.st_mode);
}

/* An existing device is written in place, never replaced by a renamed temporary: /dev/null takes
 * the data and stays a character device (commit 0); /dev/full fails at the commit with ENOSPC
 * named on the path, and stays a character device. Nothing is created in /dev. */
static void test_device_written_in_place(void **state)
{
    vmm_ofile o;
    vmm_err err;
    (void)state;
    if (!is_chr("/dev/null") || !is_chr("/dev/full"))
        fail_msg("/dev/null or /dev/full is not a character device before the test: recreate it "
                 "(mknod -m 666 /dev/null c 1 3; mknod -m 666 /dev/full c 1 7)");
    assert_int_equal(vmm_ofile_open(&o, "/dev/null", &err), 0);
    assert_int_equal(o.is_direct, 1);
    assert_string_equal(o.tmp, "");
    write_big(o.f, 1 << 20);
    assert_int_equal(vmm_ofile_commit(&o, &err), 0);
    assert_true(is_chr("/dev/null"));

    assert_int_equal(vmm_ofile_open(&o, "/dev/full", &err), 0);
    write_big(o.f, 1 << 20);
    assert_int_equal(vmm_ofile_commit(&o, &err), -1);
    assert_non_null(strstr(err.msg, "/dev/full: write error"));
    assert_non_null(strstr(err.msg, strerror(ENOSPC)));
    assert_true(is_chr("/dev/full"));
    /* a small write fails only at the flush: still reported */
    assert_int_equal(vmm_ofile_open(&o, "/dev/full", &err), 0);
    fputs("x\n", o.f);
    assert_int_equal(vmm_ofile_commit(&o, &err), -1);
    assert_non_null(strstr(err.msg, "/dev/full"));
    /* a discard closes it and removes nothing */
    assert_int_equal(vmm_ofile_open(&o, "/dev/null", &err), 0);
    vmm_ofile_discard(&o);
    assert_true(is_chr("/dev/null"));
    assert_true(is_chr("/dev/full"));
}

/* A FIFO with a reader gets every byte written and stays a FIFO; the reader (a child) counts the
 * bytes. */
static void test_fifo_written_in_place(void **state)
{
    const char *dir = fresh_dir();
    char path[512];
    struct stat st;
    vmm_ofile o;
    vmm_err err;
    pid_t pid;
    int status;
    (void)state;
    snprintf(path, sizeof path, "%s/fifo", dir);
    assert_int_equal(mkfifo(path, 0600), 0);
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        char buf[4096];
        long total = 0;
        ssize_t k;
        int fd = open(path, O_RDONLY);
        if (fd < 0) _exit(3);
        while ((k = read(fd, buf, sizeof buf)) > 0) total += k;
        _exit(total == 65 * 1000 ? 0 : 4);
    }
    assert_int_equal(vmm_ofile_open(&o, path, &err), 0);
    write_big(o.f, 65 * 1000);
    assert_int_equal(vmm_ofile_commit(&o, &err), 0);
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    assert_int_equal(stat(path, &st), 0);
    assert_true(S_ISFIFO(st.st_mode));
    assert_int_equal(count_entries(dir), 1);
}

/* A symbolic link to a regular file: the target is replaced (atomically, no temporary left) and
 * the link stays a link; a link to nothing and a socket are refused. */
static void test_symlink_and_socket(void **state)
{
    const char *dir = fresh_dir();
    char target[512], link[512], dangling[512], sock[512];
    struct stat st;
    vmm_ofile o;
    vmm_err err;
    (void)state;
    snprintf(target, sizeof target, "%s/target.csv", dir);
    snprintf(link, sizeof link, "%s/link.csv", dir);
    snprintf(dangling, sizeof dangling, "%s/dangling.csv", dir);
    assert_int_equal(vmm_test_write(target, "old\n"), 0);
    assert_int_equal(symlink("target.csv", link), 0);
    assert_int_equal(vmm_ofile_open(&o, link, &err), 0);
    fputs("new\n", o.f);
    assert_int_equal(vmm_ofile_commit(&o, &err), 0);
    assert_int_equal(lstat(link, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    assert_string_equal(slurp(target), "new\n");
    assert_int_equal(count_entries(dir), 2);

    assert_int_equal(symlink("nothing", dangling), 0);
    assert_int_equal(vmm_ofile_open(&o, dangling, &err), -1);
    assert_non_null(strstr(err.msg, "dangling.csv: cannot create: a symbolic link"));
    assert_int_equal(lstat(dangling, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    assert_int_equal(count_entries(dir), 3);

    snprintf(sock, sizeof sock, "%s/sock", dir);
    assert_int_equal(vmm_test_run(NULL, 0,
                                  "python3 -c 'import socket,sys; "
                                  "socket.socket(socket.AF_UNIX).bind(sys.argv[1])' %s",
                                  sock),
                     0);
    assert_int_equal(vmm_ofile_open(&o, sock, &err), -1);
    assert_non_null(strstr(err.msg, "sock: cannot write: is a socket"));
    assert_int_equal(stat(sock, &st), 0);
    assert_true(S_ISSOCK(st.st_mode));
}

/* Two outputs naming one file by other names, existing or not; the start-time check of an output
 * written only at the end: 0 for a new file in a writable directory, "-", /dev/null and an
 * existing file; -1 naming the path for a missing directory, a directory, a dangling link. The
 * check writes nothing. */
static void test_same_target_and_check(void **state)
{
    const char *dir = fresh_dir();
    char a[512], b[512], c[512], sub[512];
    vmm_err err;
    (void)state;
    snprintf(a, sizeof a, "%s/x.params", dir);
    snprintf(b, sizeof b, "%s/./x.params", dir);
    snprintf(c, sizeof c, "%s/y.params", dir);
    assert_int_equal(vmm_path_same_target(a, b), 1); /* neither exists */
    assert_int_equal(vmm_path_same_target(a, c), 0);
    assert_int_equal(vmm_path_same_target("-", "-"), 0);
    assert_int_equal(vmm_ofile_check(a, &err), 0);
    assert_int_equal(count_entries(dir), 0);
    assert_int_equal(vmm_test_write(a, "x\n"), 0);
    assert_int_equal(vmm_path_same_target(b, a), 1);
    assert_int_equal(symlink("x.params", c), 0);
    assert_int_equal(vmm_path_same_target(a, c), 1);
    assert_int_equal(vmm_ofile_check(a, &err), 0);
    assert_int_equal(vmm_ofile_check(c, &err), 0);
    assert_int_equal(vmm_ofile_check("-", &err), 0);
    assert_int_equal(vmm_ofile_check("/dev/null", &err), 0);
    snprintf(sub, sizeof sub, "%s/no/x.params", dir);
    assert_int_equal(vmm_ofile_check(sub, &err), -1);
    assert_non_null(strstr(err.msg, "no/x.params: cannot create"));
    assert_int_equal(vmm_ofile_check(dir, &err), -1);
    assert_non_null(strstr(err.msg, "is a directory"));
    snprintf(sub, sizeof sub, "%s/x.params/y", dir);
    assert_int_equal(vmm_ofile_check(sub, &err), -1);
    assert_non_null(strstr(err.msg, "x.params/y: cannot create"));
    snprintf(sub, sizeof sub, "%s/dangling", dir);
    assert_int_equal(symlink("nothing", sub), 0);
    assert_int_equal(vmm_ofile_check(sub, &err), -1);
    assert_non_null(strstr(err.msg, "dangling: cannot create: a symbolic link"));
    assert_int_equal(count_entries(dir), 3);
}

/* The digest of the params/.cov pair: the published FNV-1a 64 test vectors (Fowler, Noll, Vo:
 * "" cbf29ce484222325, "a" af63dc4c8601ec8c, "foobar" 85944171f73967e8), in one piece, in two
 * pieces, and of a file. */
static void test_fnv1a64_published_vectors(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char path[512];
    uint64_t h;
    vmm_err err = VMM_ERR_INIT;
    (void)state;
    assert_true(vmm_fnv1a64(VMM_FNV1A64_INIT, "", 0) == UINT64_C(0xcbf29ce484222325));
    assert_true(vmm_fnv1a64(VMM_FNV1A64_INIT, "a", 1) == UINT64_C(0xaf63dc4c8601ec8c));
    assert_true(vmm_fnv1a64(VMM_FNV1A64_INIT, "foobar", 6) == UINT64_C(0x85944171f73967e8));
    assert_true(vmm_fnv1a64(vmm_fnv1a64(VMM_FNV1A64_INIT, "foo", 3), "bar", 3) ==
                UINT64_C(0x85944171f73967e8));
    snprintf(path, sizeof path, "%s/f", dir);
    assert_int_equal(vmm_test_write(path, "foobar"), 0);
    assert_int_equal(vmm_file_fnv1a64(&h, path, &err), 0);
    assert_true(h == UINT64_C(0x85944171f73967e8));
    snprintf(path, sizeof path, "%s/missing", dir);
    assert_int_equal(vmm_file_fnv1a64(&h, path, &err), -1);
    assert_non_null(strstr(err.msg, "missing"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_commit_replaces_and_leaves_no_temporary),
        cmocka_unit_test(test_discard_keeps_old_file),
        cmocka_unit_test(test_missing_directory_and_directory_target),
        cmocka_unit_test(test_write_error_file_size_limit_keeps_old_file),
        cmocka_unit_test(test_enospc_tmpfs_keeps_old_file),
        cmocka_unit_test(test_killed_mid_write_keeps_old_file),
        cmocka_unit_test(test_pair_commits_both_or_neither),
        cmocka_unit_test(test_output_equal_to_input_is_refused),
        cmocka_unit_test(test_stdout_dev_full_is_an_error),
        cmocka_unit_test(test_device_written_in_place),
        cmocka_unit_test(test_fifo_written_in_place),
        cmocka_unit_test(test_symlink_and_socket),
        cmocka_unit_test(test_same_target_and_check),
        cmocka_unit_test(test_fnv1a64_published_vectors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
