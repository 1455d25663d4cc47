/*
 * src/host/plot_gnuplot.c -- the gnuplot process: temporary files beside the output, running
 * gnuplot on a script, and replacing the picture only when gnuplot succeeded (plot_internal.h).
 */
#include "plot_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

/* Runs `gp -c ./script picture` in dir (script and picture: base names there; the script sets
 * its output to ARG1); gnuplot's output is collected and quoted on failure, printed on stderr
 * (warnings) on success. No name reaches a shell or the script's text. */
static int run_gnuplot(const char *gp, const char *dir, const char *script, const char *picture, vmm_err *err)
{
    char sarg[4096];
    int fd[2], st;
    pid_t pid;
    char msg[2048];
    size_t len = 0;
    ssize_t k;
    char buf[512];
    /* "./" so that a script named "-x.gp" is not read as an option */
    if (strlen(script) + 3 > sizeof sarg) return vmm_err_set(err, "plot: script name too long");
    snprintf(sarg, sizeof sarg, "./%s", script);
    if (pipe(fd) != 0) return vmm_err_set(err, "plot: pipe: %s", strerror(errno));
    pid = fork();
    if (pid < 0) {
        close(fd[0]);
        close(fd[1]);
        return vmm_err_set(err, "plot: fork: %s", strerror(errno));
    }
    if (pid == 0) {
        dup2(fd[1], 1);
        dup2(fd[1], 2);
        close(fd[0]);
        close(fd[1]);
        if (chdir(dir) != 0) _exit(126);
        execl(gp, gp, "-c", sarg, picture, (char *)NULL);
        _exit(127);
    }
    close(fd[1]);
    while ((k = read(fd[0], buf, sizeof buf)) > 0) {
        size_t take = (size_t)k;
        if (len + take >= sizeof msg) take = sizeof msg - 1 - len;
        memcpy(msg + len, buf, take);
        len += take;
    }
    msg[len] = '\0';
    close(fd[0]);
    if (waitpid(pid, &st, 0) < 0) return vmm_err_set(err, "plot: waitpid: %s", strerror(errno));
    while (len && (msg[len - 1] == '\n' || msg[len - 1] == ' ')) msg[--len] = '\0';
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
        if (WIFEXITED(st) && WEXITSTATUS(st) == 126)
            return vmm_err_set(err, "plot: cannot enter directory '%s'", dir);
        if (WIFEXITED(st) && WEXITSTATUS(st) == 127)
            return vmm_err_set(err, "plot: cannot run '%s': install the Debian package gnuplot-nox", gp);
        return vmm_err_set(
            err, "gnuplot failed (%s %d) on %s/%s: %s", WIFEXITED(st) ? "exit status" : "signal",
            WIFEXITED(st) ? WEXITSTATUS(st) : WTERMSIG(st), dir, script, len ? msg : "(no message)");
    }
    /* on success, pass on gnuplot's warnings except the harmless "empty range" of a constant series */
    {
        char *line = msg, *nl;
        for (; line && *line; line = nl ? nl + 1 : NULL) {
            nl = strchr(line, '\n');
            if (nl) *nl = '\0';
            if (*line && !strstr(line, "empty y range") && !strstr(line, "empty x range") &&
                !strstr(line, "empty x2 range") && !strstr(line, "empty y2 range"))
                fprintf(stderr, "vmm plot: gnuplot: %s\n", line);
        }
    }
    return 0;
}

int vmm_plot_temp_file(char *dst, size_t size, const char *dir, const char *suffix, vmm_err *err)
{
    static unsigned long serial; /* host layer: distinct names within one process */
    int tries;
    for (tries = 0; tries < 100; tries++) {
        int fd, n = snprintf(dst, size, "%s/.vmm-plot-%ld-%lu%s", dir, (long)getpid(), serial++, suffix);
        if (n < 0 || (size_t)n >= size) return vmm_err_set(err, "%s: path too long", dir);
        fd = open(dst, O_WRONLY | O_CREAT | O_EXCL, 0666);
        if (fd >= 0) {
            close(fd);
            return 0;
        }
        if (errno != EEXIST)
            return vmm_err_set(err, "%s: cannot create a temporary file: %s", dir, strerror(errno));
    }
    return vmm_err_set(err, "%s: cannot create a temporary file (name taken)", dir);
}

int vmm_plot_commit(const char *tmp, const char *dst, vmm_err *err)
{
    int fd = open(tmp, O_RDONLY);
    if (fd < 0 || fsync(fd) != 0) {
        int e = errno;
        if (fd >= 0) close(fd);
        unlink(tmp);
        return vmm_err_set(err, "%s: cannot sync %s: %s", dst, tmp, strerror(e));
    }
    close(fd);
    if (rename(tmp, dst) != 0) {
        int e = errno;
        unlink(tmp);
        return vmm_err_set(err, "%s: cannot replace it: %s", dst, strerror(e));
    }
    return 0;
}

int vmm_plot_gnuplot_draw(const char *gp, const char *dir, const char *script, const char *out, vmm_err *err)
{
    char tmp[4096];
    struct stat st;
    if (vmm_plot_temp_file(tmp, sizeof tmp, dir, ".tmp", err)) return -1;
    if (run_gnuplot(gp, dir, script, vmm_plot_base_name(tmp), err)) {
        unlink(tmp);
        return -1;
    }
    if (stat(tmp, &st) != 0 || st.st_size == 0) {
        unlink(tmp);
        return vmm_err_set(err, "gnuplot wrote no picture %s (script %s/%s)", out, dir, script);
    }
    return vmm_plot_commit(tmp, out, err);
}
