/* The FMI 2.0 logger of the batch master (fmi2CallbackLogger).
 *
 * The callback is variadic (printf-like); stable Rust cannot define a
 * variadic function, so it is C. It formats the message (vsnprintf) and
 * hands it to the instance's environment, whose first field is a plain Rust
 * function (batch_master::fmu::Messages), which keeps it for the error
 * that the failing call turns into. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void *fmi2ComponentEnvironment;
typedef const char *fmi2String;
typedef int fmi2Status;

typedef void (*batch_master_sink)(fmi2ComponentEnvironment environment, fmi2Status status, fmi2String category,
                                  fmi2String message);
struct batch_master_environment {
    batch_master_sink sink;
};

void batch_master_logger(fmi2ComponentEnvironment environment, fmi2String instance_name, fmi2Status status,
                         fmi2String category, fmi2String message, ...) {
    va_list args, again;
    int length;
    char *text;
    (void)instance_name;
    va_start(args, message);
    va_copy(again, args);
    length = message ? vsnprintf(NULL, 0, message, args) : -1;
    text = length >= 0 ? malloc((size_t)length + 1) : NULL;
    if (text) {
        vsnprintf(text, (size_t)length + 1, message, again);
    }
    va_end(again);
    va_end(args);
    if (environment && ((struct batch_master_environment *)environment)->sink) {
        ((struct batch_master_environment *)environment)->sink(environment, status, category,
                                                               text ? text : "<unformattable message>");
    }
    free(text);
}
