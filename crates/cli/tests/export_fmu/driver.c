/* A co-simulation master for the tests: loads an FMU's binary with dlopen and
   steps it over rows read from stdin, "t h in_1 ... in_n" (h = 0: no step),
   printing for each row the Real then Boolean outputs read after the row's
   inputs are set and before the step.
   Usage: driver LIB.so GUID "in vrs" "real out vrs" "bool out vrs" ["param vr=value ..."] */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *Component;
typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *allocate, *release, *step_finished, *env;
} Callbacks;

static void logger(void *env, const char *name, int status, const char *category,
                   const char *message, ...) {
    va_list ap;
    (void)env;
    va_start(ap, message);
    fprintf(stderr, "[%s %d %s] ", name, status, category);
    vfprintf(stderr, message, ap);
    fprintf(stderr, "\n");
    va_end(ap);
}

static void *sym(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(4);
    }
    return f;
}

static int parse(const char *s, unsigned int *out) {
    int n = 0;
    char *end;
    while (*s) {
        unsigned long v = strtoul(s, &end, 10);
        if (end == s) break;
        out[n++] = (unsigned int)v;
        s = end;
    }
    return n;
}

int main(int argc, char **argv) {
    unsigned int in[16], ro[16], bo[16], pv[16];
    double inv[16], rv[16], pval[16];
    int bv[16], nin, nro, nbo, np = 0, i;
    char line[4096];
    void *lib;
    Component c;
    Callbacks cb = {logger, NULL, NULL, NULL, NULL};
    Component (*instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int);
    int (*setup)(Component, int, double, double, int, double);
    int (*enter)(Component), (*exit_init)(Component), (*terminate)(Component);
    void (*release)(Component);
    int (*set_real)(Component, const unsigned int *, size_t, const double *);
    int (*get_real)(Component, const unsigned int *, size_t, double *);
    int (*get_bool)(Component, const unsigned int *, size_t, int *);
    int (*do_step)(Component, double, double, int);
    if (argc < 6) return 2;
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 4;
    }
    *(void **)&instantiate = sym(lib, "fmi2Instantiate");
    *(void **)&setup = sym(lib, "fmi2SetupExperiment");
    *(void **)&enter = sym(lib, "fmi2EnterInitializationMode");
    *(void **)&exit_init = sym(lib, "fmi2ExitInitializationMode");
    *(void **)&terminate = sym(lib, "fmi2Terminate");
    *(void **)&release = sym(lib, "fmi2FreeInstance");
    *(void **)&set_real = sym(lib, "fmi2SetReal");
    *(void **)&get_real = sym(lib, "fmi2GetReal");
    *(void **)&get_bool = sym(lib, "fmi2GetBoolean");
    *(void **)&do_step = sym(lib, "fmi2DoStep");
    nin = parse(argv[3], in);
    nro = parse(argv[4], ro);
    nbo = parse(argv[5], bo);
    if (argc > 6) {
        const char *s = argv[6];
        char *end;
        while (*s) {
            pv[np] = (unsigned int)strtoul(s, &end, 10);
            if (end == s || *end != '=') break;
            pval[np++] = strtod(end + 1, &end);
            s = end;
            while (*s == ' ') ++s;
        }
    }
    c = instantiate("test", 1, argv[2], "", &cb, 0, 0);
    if (!c) return 5;
    if (setup(c, 0, 0.0, 0.0, 0, 0.0) || enter(c)) return 6;
    if (np && set_real(c, pv, (size_t)np, pval)) return 6;
    if (exit_init(c)) return 6;
    while (fgets(line, sizeof line, stdin)) {
        double t, h;
        char *p = line, *end;
        t = strtod(p, &end);
        p = end;
        h = strtod(p, &end);
        p = end;
        for (i = 0; i < nin; ++i) {
            inv[i] = strtod(p, &end);
            p = end;
        }
        if (set_real(c, in, (size_t)nin, inv)) return 7;
        if (get_real(c, ro, (size_t)nro, rv)) {
            printf("error\n");
        } else {
            if (nbo && get_bool(c, bo, (size_t)nbo, bv)) return 8;
            for (i = 0; i < nro; ++i) printf(i ? " %.17g" : "%.17g", rv[i]);
            for (i = 0; i < nbo; ++i) printf(" %d", bv[i]);
            printf("\n");
        }
        if (h > 0.0 && do_step(c, t, h, 1)) {
            printf("step-error\n");
            return 0;
        }
    }
    terminate(c);
    release(c);
    return 0;
}
