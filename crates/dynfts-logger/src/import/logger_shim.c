/* The FMI 2.0 logger is C-variadic, which stable Rust cannot define. This shim formats
 * the message with vsnprintf and hands the finished text to a Rust callback.
 * componentEnvironment points to a dynfts_log_sink owned by the master. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct {
    void (*deliver)(void *context, const char *instance, int status, const char *category,
                    const char *message);
    void *context;
} dynfts_log_sink;

void dynfts_fmi2_logger(void *env, const char *instance, int status, const char *category,
                        const char *format, ...) {
    dynfts_log_sink *sink = (dynfts_log_sink *)env;
    if (sink == NULL || sink->deliver == NULL || format == NULL) {
        return;
    }
    char small[1024];
    va_list ap;
    va_start(ap, format);
    int n = vsnprintf(small, sizeof small, format, ap);
    va_end(ap);
    if (n < 0) {
        sink->deliver(sink->context, instance, status, category, "(unformattable log message)");
        return;
    }
    if ((size_t)n < sizeof small) {
        sink->deliver(sink->context, instance, status, category, small);
        return;
    }
    char *big = (char *)malloc((size_t)n + 1);
    if (big == NULL) {
        sink->deliver(sink->context, instance, status, category, small);
        return;
    }
    va_start(ap, format);
    vsnprintf(big, (size_t)n + 1, format, ap);
    va_end(ap);
    sink->deliver(sink->context, instance, status, category, big);
    free(big);
}
