/* A game loop in C over the crowdfit C ABI: load a graph, tick at a variable rate
 * around 60 Hz, print the actions that start and end, and show how bad input is refused.
 *
 *   cargo build -p crowdfit_ffi
 *   gcc -std=c11 -Wall -Wextra -Icrates/ffi/include crates/ffi/examples/game_loop.c \
 *       target/debug/libcrowdfit_ffi.a -lpthread -ldl -lm -o game_loop
 *   ./game_loop out/demo/graph/graph.bin
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "crowdfit.h"

static int check(CfStatus s, const char *what) {
    if (s != CF_STATUS_OK) {
        fprintf(stderr, "%s failed (%d): %s\n", what, (int)s, cf_last_error());
        return 0;
    }
    return 1;
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: game_loop GRAPH.bin\n");
        return 2;
    }
    if (cf_abi_version() != CF_ABI_VERSION) {
        fprintf(stderr, "built against ABI %u, library has %u\n", CF_ABI_VERSION, cf_abi_version());
        return 1;
    }
    CfGraph *graph = NULL;
    if (!check(cf_graph_load(argv[1], &graph), "cf_graph_load")) return 1;
    printf("graph: %u actions at %.0f fps\n", cf_graph_action_count(graph), cf_graph_fps(graph));

    CfParams params = cf_params_default();
    params.seed = 7;
    CfFitter *fitter = NULL;
    if (!check(cf_fitter_new(graph, &params, &fitter), "cf_fitter_new")) return 1;
    /* The fitter keeps its own share of the graph; names stay valid while `graph` lives. */

    /* Two friends walking east side by side, a stranger walking west, a shop window.
       The friends are one group: each other's companions, whom they may talk with. */
    if (!check(cf_fitter_set_group(fitter, 1, 7), "cf_fitter_set_group")) return 1;
    if (!check(cf_fitter_set_group(fitter, 2, 7), "cf_fitter_set_group")) return 1;
    CfPoi window = {100, 10.0, 4.0};
    CfAgent agents[3];
    double t = 0.0;
    unsigned started = 0, ended = 0, frames = 0;
    unsigned seed = 12345;
    for (int tick = 0; tick < 1200; tick++) {
        seed = seed * 1103515245u + 12345u;
        double dt = (0.6 + 0.8 * ((seed >> 16) & 0x7fff) / 32767.0) / 60.0; /* jittered */
        t += dt;
        agents[0] = (CfAgent){1, 1.3 * t, 2.0, 0, 0, 0};
        agents[1] = (CfAgent){2, 1.3 * t, 2.75, 0, 0, 0};
        agents[2] = (CfAgent){3, 20.0 - 1.2 * t, 3.3, 0, 0, 0};
        if (tick == 300 || tick == 500) {
            /* The stranger walks off screen and back: off, it costs almost nothing and its
               actions go on as if fitted; back, it looks at its stimuli again. */
            unsigned level = tick == 300 ? CF_DETAIL_OFF : CF_DETAIL_FULL;
            if (!check(cf_fitter_set_detail(fitter, 3, level, 0.0), "cf_fitter_set_detail"))
                return 1;
            printf("t %6.2f s: agent 3 %s\n", t, tick == 300 ? "off screen" : "back on screen");
        }
        if (tick == 600) {
            /* The player saves: the crowd goes into the save file; loading the game
               restores it over the same graph, where it stood. */
            uint8_t *save = NULL;
            size_t save_len = 0;
            if (!check(cf_fitter_snapshot(fitter, &save, &save_len), "cf_fitter_snapshot"))
                return 1;
            cf_fitter_free(fitter);
            fitter = NULL;
            if (!check(cf_fitter_restore(graph, save, save_len, &fitter), "cf_fitter_restore"))
                return 1;
            cf_bytes_free(save, save_len);
            printf("t %6.2f s: saved and restored the crowd (%zu bytes)\n", t, save_len);
        }
        if (!check(cf_fitter_advance(fitter, dt, agents, 3, &window, 1), "cf_fitter_advance"))
            return 1;
        frames += cf_fitter_frames_run(fitter);
        size_t n = 0;
        const CfEvent *ev = cf_fitter_events(fitter, &n);
        for (size_t i = 0; i < n; i++) {
            const char *name = cf_graph_action_name(graph, ev[i].action);
            if (ev[i].kind == CF_EVENT_STARTED) started++;
            else if (ev[i].kind == CF_EVENT_ENDED) ended++;
            /* CF_EVENT_ANSWERED: the one talked to talks back; turn both heads. */
            printf("t %6.2f s frame %4lld: agent %llu %s %s", t, (long long)ev[i].frame,
                   (unsigned long long)ev[i].agent,
                   ev[i].kind == CF_EVENT_STARTED ? "starts"
                   : ev[i].kind == CF_EVENT_ENDED ? "ends" : "is answered in", name);
            if (ev[i].target_kind == CF_TARGET_AGENT)
                printf(" -> agent %llu", (unsigned long long)ev[i].target);
            else if (ev[i].target_kind == CF_TARGET_POI)
                printf(" -> poi %llu", (unsigned long long)ev[i].target);
            printf("\n");
        }
    }
    size_t ntags = 0;
    const CfTag *tags = cf_fitter_tags(fitter, &ntags);
    CfWalking walking;
    if (!check(cf_graph_walking(graph, tags[0].action, &walking), "cf_graph_walking"))
        return 1;
    double speed = 1.0;
    if (!check(cf_fitter_speed_factor(fitter, tags[0].agent, &speed), "cf_fitter_speed_factor"))
        return 1;
    printf("after %.1f s: %u graph frames, %u started, %u ended; agent %llu: its action's mean "
           "speed x%.2f, its own x%.2f now\n",
           t, frames, started, ended, (unsigned long long)tags[0].agent, walking.speed_ratio, speed);

    /* Bad input is refused with a status and a message, and changes nothing. */
    agents[0].x = NAN;
    CfStatus s = cf_fitter_advance(fitter, 0.016, agents, 3, &window, 1);
    printf("NaN position: status %d: %s\n", (int)s, cf_last_error());
    if (s != CF_STATUS_BAD_INPUT) return 1;
    agents[0].x = 1.0;
    s = cf_fitter_step_at(fitter, t - 1.0, agents, 3, &window, 1);
    printf("time backwards: status %d: %s\n", (int)s, cf_last_error());
    if (s != CF_STATUS_BAD_INPUT) return 1;
    uint16_t dance = 0;
    s = cf_graph_action_id(graph, "dance", &dance);
    printf("unknown action: status %d: %s\n", (int)s, cf_last_error());
    if (s != CF_STATUS_UNKNOWN_ACTION) return 1;
    s = cf_fitter_set_action_weight(fitter, 999, 2.0);
    printf("unknown action id: status %d: %s\n", (int)s, cf_last_error());
    if (s != CF_STATUS_UNKNOWN_ACTION) return 1;
    s = cf_fitter_set_detail(fitter, 1, CF_DETAIL_REDUCED, -1.0);
    printf("bad detail: status %d: %s\n", (int)s, cf_last_error());
    if (s != CF_STATUS_BAD_PARAMETER) return 1;
    s = cf_fitter_advance(NULL, 0.016, agents, 3, NULL, 0);
    printf("null fitter: status %d: %s\n", (int)s, cf_last_error());
    if (s != CF_STATUS_NULL_ARGUMENT) return 1;

    cf_fitter_free(fitter);
    cf_graph_free(graph);
    if (frames == 0 || started == 0) return 1;
    printf("ok\n");
    return 0;
}
