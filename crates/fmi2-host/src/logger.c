/* The FMI 2.0 logger of the test host (fmi2CallbackLogger), for the Rust
 * tests, the benchmarks and the memory-check example.
 *
 * fmi2CallbackLogger is variadic (printf-like). Stable Rust can call a
 * variadic C function but cannot define one, and calling a non-variadic Rust
 * function through a variadic pointer type is undefined behaviour in Rust's
 * terms even where the x86_64 SysV ABI happens to make it work. So the
 * logger is C, with the exact prototype of fmi2FunctionTypes.h. It formats
 * the message as a host does (vsnprintf) and hands the format and the
 * formatted text to the environment's sink, a plain (non-variadic) function
 * that Rust defines; without an environment it prints to stderr. It counts
 * every call, so that the benchmarks can show that no message (hence no
 * formatting) is produced on the step path. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void *fmi2ComponentEnvironment;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;

/* What an environment starts with (fmi2_host::Log is #[repr(C)] with this
 * as its first field). */
typedef void (*fmi2_host_sink)(fmi2ComponentEnvironment environment, fmi2String instance_name, fmi2Status status,
                               fmi2String category, fmi2String format, fmi2String message);
struct fmi2_host_environment {
    fmi2_host_sink sink;
};

static unsigned long long log_count = 0;

void fmi2_host_logger(fmi2ComponentEnvironment environment, fmi2String instance_name, fmi2Status status,
                      fmi2String category, fmi2String message, ...) {
    va_list args, again;
    int length;
    char *text;
    ++log_count;
    va_start(args, message);
    va_copy(again, args);
    length = message ? vsnprintf(NULL, 0, message, args) : -1;
    text = length >= 0 ? malloc((size_t)length + 1) : NULL;
    if (text) {
        vsnprintf(text, (size_t)length + 1, message, again);
    }
    va_end(again);
    va_end(args);
    if (environment && ((struct fmi2_host_environment *)environment)->sink) {
        ((struct fmi2_host_environment *)environment)
            ->sink(environment, instance_name, status, category, message, text ? text : "<unformattable>");
    } else {
        fprintf(stderr, "[%s] %s (status %d): %s\n", instance_name ? instance_name : "?", category ? category : "?",
                (int)status, text ? text : "<unformattable>");
    }
    free(text);
}

/* How many messages the logger has received so far. */
unsigned long long fmi2_host_log_count(void) { return log_count; }
