/* The FMI 2.0 logger the benchmark hosts pass to fmi2Instantiate.
 *
 * fmi2CallbackLogger is variadic (printf-like). Stable Rust can call a
 * variadic C function but cannot define one, and calling a non-variadic Rust
 * function through a variadic pointer type is undefined behaviour in Rust's
 * terms even where the x86_64 SysV ABI happens to make it work. So the
 * logger is C, with the exact prototype of fmi2FunctionTypes.h.
 *
 * It prints each message to stderr and counts the calls, so that the
 * benchmarks can show that no message (hence no formatting) is produced on
 * the step path. */
#include <stdarg.h>
#include <stdio.h>

typedef void *fmi2ComponentEnvironment;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;

static unsigned long long log_count = 0;

void flexjoint_bench_logger(fmi2ComponentEnvironment environment, fmi2String instance_name, fmi2Status status,
                            fmi2String category, fmi2String message, ...) {
    va_list args;
    (void)environment;
    ++log_count;
    fprintf(stderr, "[%s] %s (status %d): ", instance_name ? instance_name : "?", category ? category : "?",
            (int)status);
    va_start(args, message);
    vfprintf(stderr, message, args);
    va_end(args);
    fputc('\n', stderr);
}

/* How many messages the logger has received so far. */
unsigned long long flexjoint_bench_log_count(void) { return log_count; }
