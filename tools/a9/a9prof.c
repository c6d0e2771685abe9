/* SPDX-License-Identifier: GPL-2.0-or-later */
/*
 * a9prof: a QEMU TCG plugin that counts what a Cortex-A9 would execute for an
 * arm32 (A32/T32, VFPv3, NEON) user-mode program, for zynqtag's A9 cost model
 * (tools/a9/model.py, docs/a9-model.md). Written against QEMU's plugin API
 * (qemu-plugin.h from Debian's qemu source package, tools/a9/qemu-plugins.sh),
 * in the manner of QEMU's own contrib/plugins (howvec.c, cache.c).
 *
 * Per guest thread (vCPU) it counts
 *   - instructions by class (integer ALU, multiply, load, store, load/store
 *     multiple with their registers, branch, VFP, NEON D and Q arithmetic,
 *     multiplies and permutes, NEON loads/stores with their registers, moves
 *     between NEON/VFP and core registers), classified from the disassembly;
 *   - a two-level cache: L1 I and L1 D per core, one L2 shared by all, with
 *     the A9's geometry by default (32 KB 4-way L1s, 512 KB 8-way L2, 32-byte
 *     lines; LRU replacement), write-allocate; L2 misses that continue a
 *     stream of ascending lines are counted apart (a prefetcher hides them);
 *   - accesses to memory a device writes (DMA regions declared by the
 *     program with a marker call, tools/a9/a9mark.h): transactions, bytes and
 *     the cache misses they caused, so the model can price them as uncached.
 *
 * It writes a snapshot of every counter at every clock_gettime/gettimeofday
 * call and every marker call (the detector times its stages with the clock),
 * with the host's monotonic time, to out=FILE:
 *   H name...                     counter names, once
 *   E seq kind vcpu t_ns a b      an event: kind clk or mark (op in a)
 *   C vcpu value...               after each E: the counters of each vCPU
 *
 * Options: out=FILE, l1size=, l1assoc=, l2size=, l2assoc=, line= (bytes),
 * hot=FILE (executions of each translated block, for finding hot loops).
 */
#include <ctype.h>
#include <inttypes.h>
#include <pthread.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <qemu-plugin.h>

#include "a9mark.h"

QEMU_PLUGIN_EXPORT int qemu_plugin_version = QEMU_PLUGIN_VERSION;

#define MAX_VCPUS 16

/* instruction classes, then the other counters: one table of names */
#define COUNTERS(X)                                                         \
    X(alu) X(mul) X(load) X(store) X(ldm) X(stm) X(branch) X(it) X(other)  \
    X(vfp_alu) X(vfp_mul) X(vfp_div32) X(vfp_div64) X(vfp_ls)               \
    X(neon_d_alu) X(neon_q_alu) X(neon_d_mul) X(neon_q_mul) X(neon_d_perm) \
    X(neon_q_perm) X(neon_ls) X(to_core) X(from_core) X(unknown)           \
    X(ldm_regs) X(stm_regs) X(vfp_ls_regs) X(neon_ls_regs)                 \
    X(insns) X(tbs) X(l1i_acc) X(l1i_miss) X(l1d_rd) X(l1d_wr)             \
    X(l1d_rd_miss) X(l1d_wr_miss) X(l2_acc) X(l2_miss) X(l2_miss_seq)      \
    X(l2_wr_miss) X(dma_rd_tx) X(dma_rd_bytes) X(dma_wr_tx) X(dma_l1_miss) \
    X(dma_l2_miss) X(dma_l2_miss_seq) X(syscalls)

enum {
#define ENUM(n) C_##n,
    COUNTERS(ENUM)
#undef ENUM
    N_COUNTERS
};
static const char *const counter_names[] = {
#define NAME(n) #n,
    COUNTERS(NAME)
#undef NAME
};
#define N_CLASSES (C_unknown + 1)

typedef struct {
    uint32_t *tags; /* sets * ways, line number + 1, 0 = empty; way 0 = most recent */
    int sets, ways;
} Cache;

#define STREAMS 8
typedef struct {
    uint64_t c[N_COUNTERS];
    Cache l1i, l1d;
    uint64_t stream_next[STREAMS]; /* next line of each ascending stream */
    int stream_victim;
    const void *last_insn; /* de-duplicates the element accesses of one instruction */
    uint64_t last_line, last_tb;
    bool last_store;
} Vcpu;

typedef struct TbInfo {
    uint64_t vaddr, execs; /* for hot=FILE */
    int n;
    uint8_t cls[64]; /* class of each counted kind (distinct) */
    uint16_t cnt[64];
    int ncls;
    uint64_t lines[64]; /* distinct I-cache lines */
    int nlines;
    uint16_t extra_ldm, extra_stm, extra_vfp, extra_neon;
} TbInfo;
static TbInfo **all_tbs;
static size_t ntbs, tbs_cap;

typedef struct {
    uint8_t cls;
} InsnInfo;

static Vcpu vcpus[MAX_VCPUS];
static Cache l2;
static pthread_mutex_t l2_lock = PTHREAD_MUTEX_INITIALIZER;
static pthread_mutex_t out_lock = PTHREAD_MUTEX_INITIALIZER;
static int line_shift = 5;
static int l1_size = 32768, l1_assoc = 4, l2_size = 524288, l2_assoc = 8, line_bytes = 32;
static FILE *out;
static uint64_t seq;
static const char *hot_path; /* hot=FILE: executions of every translated block */

#define MAX_DMA 128
static struct {
    uint64_t lo, hi;
} dma[MAX_DMA];
static int ndma;

/* ---------------------------------------------------------------- cache */

static bool cache_init(Cache *c, int size, int ways)
{
    c->ways = ways;
    c->sets = size / (line_bytes * ways);
    if (c->sets <= 0 || (c->sets & (c->sets - 1)))
        return false;
    c->tags = calloc((size_t)c->sets * ways, sizeof(uint32_t));
    return c->tags != NULL;
}

/* true on a hit; on a miss the line is filled (LRU victim) */
static bool cache_access(Cache *c, uint64_t line)
{
    uint32_t tag = (uint32_t)line + 1;
    uint32_t *set = c->tags + (size_t)(line & (c->sets - 1)) * c->ways;
    int w;
    for (w = 0; w < c->ways; w++)
        if (set[w] == tag)
            break;
    bool hit = w < c->ways;
    if (!hit)
        w = c->ways - 1;
    memmove(set + 1, set, (size_t)w * sizeof(uint32_t));
    set[0] = tag;
    return hit;
}

static void cache_drop(Cache *c, uint64_t line)
{
    uint32_t tag = (uint32_t)line + 1;
    uint32_t *set = c->tags + (size_t)(line & (c->sets - 1)) * c->ways;
    for (int w = 0; w < c->ways; w++)
        if (set[w] == tag) {
            memmove(set + w, set + w + 1, (size_t)(c->ways - 1 - w) * sizeof(uint32_t));
            set[c->ways - 1] = 0;
        }
}

/* an L1 miss goes to L2; returns true if L2 missed too */
static bool l2_access(Vcpu *v, uint64_t line, bool store, bool in_dma)
{
    pthread_mutex_lock(&l2_lock);
    bool hit = cache_access(&l2, line);
    pthread_mutex_unlock(&l2_lock);
    v->c[C_l2_acc]++;
    if (hit)
        return false;
    v->c[C_l2_miss]++;
    if (store)
        v->c[C_l2_wr_miss]++;
    bool seq_hit = false;
    for (int s = 0; s < STREAMS; s++)
        if (line == v->stream_next[s] || line == v->stream_next[s] + 1) {
            v->stream_next[s] = line + 1;
            seq_hit = true;
            break;
        }
    if (!seq_hit) {
        v->stream_next[v->stream_victim] = line + 1;
        v->stream_victim = (v->stream_victim + 1) % STREAMS;
    } else {
        v->c[C_l2_miss_seq]++;
        if (in_dma)
            v->c[C_dma_l2_miss_seq]++;
    }
    if (in_dma)
        v->c[C_dma_l2_miss]++;
    return true;
}

static bool in_dma_region(uint64_t a)
{
    for (int i = 0; i < ndma; i++)
        if (a >= dma[i].lo && a < dma[i].hi)
            return true;
    return false;
}

/* -------------------------------------------------------------- execution */

static void vcpu_tb_exec(unsigned int vi, void *udata)
{
    const TbInfo *t = udata;
    Vcpu *v = &vcpus[vi % MAX_VCPUS];
    ((TbInfo *)udata)->execs++; /* racy with threads: for hot=FILE only */
    v->c[C_tbs]++;
    v->c[C_insns] += t->n;
    for (int i = 0; i < t->ncls; i++)
        v->c[t->cls[i]] += t->cnt[i];
    v->c[C_ldm_regs] += t->extra_ldm;
    v->c[C_stm_regs] += t->extra_stm;
    v->c[C_vfp_ls_regs] += t->extra_vfp;
    v->c[C_neon_ls_regs] += t->extra_neon;
    for (int i = 0; i < t->nlines; i++) {
        v->c[C_l1i_acc]++;
        if (!cache_access(&v->l1i, t->lines[i])) {
            v->c[C_l1i_miss]++;
            l2_access(v, t->lines[i], false, false);
        }
    }
}

static void vcpu_mem(unsigned int vi, qemu_plugin_meminfo_t info, uint64_t vaddr, void *udata)
{
    Vcpu *v = &vcpus[vi % MAX_VCPUS];
    const bool store = qemu_plugin_mem_is_store(info);
    const unsigned size = 1u << qemu_plugin_mem_size_shift(info);
    const uint64_t line = vaddr >> line_shift;
    const bool dmar = ndma && in_dma_region(vaddr);
    if (dmar && !store)
        v->c[C_dma_rd_bytes] += size;
    /* QEMU splits a NEON or multiple load into element accesses: one
     * instruction's accesses to one line are one cache access, one bus
     * transaction */
    if (v->last_insn == udata && v->last_line == line && v->last_tb == v->c[C_tbs] &&
        v->last_store == store)
        return;
    v->last_insn = udata;
    v->last_line = line;
    v->last_tb = v->c[C_tbs];
    v->last_store = store;
    if (dmar) {
        if (store)
            v->c[C_dma_wr_tx]++;
        else
            v->c[C_dma_rd_tx]++;
    }
    v->c[store ? C_l1d_wr : C_l1d_rd]++;
    if (cache_access(&v->l1d, line))
        return;
    v->c[store ? C_l1d_wr_miss : C_l1d_rd_miss]++;
    if (dmar)
        v->c[C_dma_l1_miss]++;
    l2_access(v, line, store, dmar);
}

/* ---------------------------------------------------------- classification */

static int count_regs(const char *ops)
{
    /* registers in a {...} list: d0-d3 ranges, q registers count two */
    const char *b = strchr(ops, '{');
    if (!b)
        return 1;
    int n = 0;
    for (const char *p = b + 1; *p && *p != '}'; p++) {
        if ((*p == 'd' || *p == 's' || *p == 'q' || *p == 'r') && isdigit((unsigned char)p[1]) &&
            (p == b + 1 || !isalnum((unsigned char)p[-1]))) {
            int w = *p == 'q' ? 2 : 1;
            int lo = atoi(p + 1);
            const char *q = p + 1;
            while (isdigit((unsigned char)*q))
                q++;
            if (*q == '-' && isalpha((unsigned char)q[1])) {
                int hi = atoi(q + 2);
                n += (hi - lo + 1) * w;
                p = q + 1;
            } else if (*q == '[') {
                n += 1; /* one lane of a register */
            } else {
                n += w;
            }
        } else if (p[0] == 'l' && p[1] == 'r') {
            n++;
        } else if (p[0] == 'p' && p[1] == 'c') {
            n++;
        } else if ((p[0] == 's' && (p[1] == 'b' || p[1] == 'l' || p[1] == 'p')) ||
                   (p[0] == 'f' && p[1] == 'p') || (p[0] == 'i' && p[1] == 'p')) {
            if (p == b + 1 || !isalnum((unsigned char)p[-1]))
                n++;
        }
    }
    return n ? n : 1;
}

static bool has_reg(const char *ops, char kind)
{
    for (const char *p = ops; *p; p++)
        if (*p == kind && isdigit((unsigned char)p[1]) &&
            (p == ops || !isalnum((unsigned char)p[-1])))
            return true;
    return false;
}

static bool first_is_core(const char *ops)
{
    while (*ops == ' ')
        ops++;
    if (ops[0] == 'r' && isdigit((unsigned char)ops[1]))
        return true;
    static const char *const names[] = {"sb", "sl", "fp", "ip", "sp", "lr", "apsr"};
    for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); i++)
        if (!strncmp(ops, names[i], strlen(names[i])))
            return true;
    return false;
}

static bool any_core(const char *ops)
{
    if (has_reg(ops, 'r'))
        return true;
    static const char *const names[] = {"sb", "sl", "fp", "ip", "lr", "apsr"};
    for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); i++) {
        const char *p = strstr(ops, names[i]);
        if (p && (p == ops || !isalnum((unsigned char)p[-1])))
            return true;
    }
    return false;
}

static bool root_in(const char *root, const char *const *set)
{
    for (; *set; set++)
        if (!strcmp(root, *set))
            return true;
    return false;
}

/* class of one instruction; *regs: registers moved by multiple transfers */
static int classify(const char *dis, int *regs)
{
    char m[32];
    int i = 0;
    *regs = 0;
    while (dis[i] && dis[i] != ' ' && dis[i] != '\t' && i < 31) {
        m[i] = (char)tolower((unsigned char)dis[i]);
        i++;
    }
    m[i] = 0;
    const char *ops = dis + i;
    char root[32];
    strcpy(root, m);
    char *dot = strchr(root, '.');
    const char *type = "";
    if (dot) {
        *dot = 0;
        type = m + (dot - root) + 1;
    }
    if (!m[0])
        return C_unknown;

    if (m[0] == 'v') {
        if (!strncmp(root, "vld", 3) || !strncmp(root, "vst", 3)) {
            if (isdigit((unsigned char)root[3])) {
                *regs = count_regs(ops);
                return C_neon_ls;
            }
            *regs = (root[3] == 'm') ? count_regs(ops) : 1; /* vldm/vstm, vldr/vstr */
            return C_vfp_ls;
        }
        if (!strcmp(root, "vpush") || !strcmp(root, "vpop")) {
            *regs = count_regs(ops);
            return C_vfp_ls;
        }
        if (!strcmp(root, "vmrs"))
            return C_to_core;
        if (!strcmp(root, "vmsr"))
            return C_from_core;
        if (!strcmp(root, "vmov") && any_core(ops))
            return first_is_core(ops) ? C_to_core : C_from_core;
        const bool q = has_reg(ops, 'q');
        const bool f64 = strstr(type, "f64") != NULL;
        const bool f32 = strstr(type, "f32") != NULL;
        const bool vfp = f64 || ((f32 || !type[0]) && has_reg(ops, 's') && !q) ||
                         (!type[0] && !q && !has_reg(ops, 'd'));
        if (vfp) {
            if (!strcmp(root, "vdiv") || !strcmp(root, "vsqrt"))
                return f64 ? C_vfp_div64 : C_vfp_div32;
            static const char *const vmul[] = {"vmul", "vmla",  "vmls",  "vnmul", "vnmla",
                                               "vnmls", "vfma", "vfms", NULL};
            return root_in(root, vmul) ? C_vfp_mul : C_vfp_alu;
        }
        static const char *const nmul[] = {"vmul",    "vmla",     "vmls",    "vmull",
                                           "vmlal",   "vmlsl",    "vqdmulh", "vqrdmulh",
                                           "vqdmull", "vqdmlal",  "vqdmlsl", "vrecps",
                                           "vrsqrts", "vfma",     "vfms",    NULL};
        static const char *const nperm[] = {"vzip",   "vuzp",   "vtrn",  "vext",  "vtbl",
                                            "vtbx",   "vdup",   "vswp",  "vrev16", "vrev32",
                                            "vrev64", NULL};
        if (!strcmp(root, "vdup") && any_core(ops))
            return C_from_core;
        if (root_in(root, nmul))
            return q ? C_neon_q_mul : C_neon_d_mul;
        if (root_in(root, nperm))
            return q ? C_neon_q_perm : C_neon_d_perm;
        return q ? C_neon_q_alu : C_neon_d_alu;
    }
    if (!strncmp(root, "it", 2) && strlen(root) <= 4 && strspn(root + 2, "te") == strlen(root + 2))
        return C_it;
    if (!strcmp(root, "push") || !strncmp(root, "stm", 3)) {
        *regs = count_regs(ops);
        return C_stm;
    }
    if (!strcmp(root, "pop") || !strncmp(root, "ldm", 3)) {
        *regs = count_regs(ops);
        return C_ldm;
    }
    if (!strncmp(root, "ldr", 3) || !strncmp(root, "ldaex", 5))
        return C_load;
    if (!strncmp(root, "str", 3))
        return C_store;
    static const char *const conds[] = {"",   "eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl",
                                        "vs", "vc", "hi", "ls", "ge", "lt", "gt", "le", "al",
                                        NULL};
    if (root[0] == 'b') {
        if (root_in(root + 1, conds) || !strcmp(root, "bl") || !strcmp(root, "blx") ||
            !strcmp(root, "bx") || (!strncmp(root, "bx", 2) && root_in(root + 2, conds)) ||
            (!strncmp(root, "bl", 2) && strlen(root) == 4 && root_in(root + 2, conds)))
            return C_branch;
    }
    if (!strcmp(root, "cbz") || !strcmp(root, "cbnz") || !strcmp(root, "tbb") ||
        !strcmp(root, "tbh"))
        return C_branch;
    static const char *const muls[] = {"mul",   "muls",  "mla",   "mls",   "umull", "umulls",
                                       "smull", "smulls", "umlal", "smlal", "umaal", "smmul",
                                       "smmla", "smmls", "smulbb", "smulbt", "smultb",
                                       "smultt", "smulwb", "smulwt", "smlabb", "smlabt",
                                       "smlatb", "smlatt", "smlawb", "smlawt", "smuad",
                                       "smusd", "smlad", "smlsd", "smlald", "smlsld", NULL};
    char base[32];
    strcpy(base, root);
    /* A32 condition suffixes on multiplies (muleq): strip two letters if they are one */
    size_t bl = strlen(base);
    if (bl > 3 && root_in(base + bl - 2, conds) && !root_in(base, muls))
        base[bl - 2] = 0;
    if (root_in(base, muls))
        return C_mul;
    static const char *const sys[] = {"svc", "dmb", "dsb", "isb", "mrc", "mcr", "nop",
                                      "yield", "wfe", "wfi", "sev", "bkpt", "udf", "pld",
                                      "pli", "clrex", "mrs", "msr", "cps", "setend", NULL};
    if (root_in(base, sys))
        return C_other;
    return C_alu;
}

static void vcpu_tb_trans(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
    (void)id;
    const size_t n = qemu_plugin_tb_n_insns(tb);
    TbInfo *t = calloc(1, sizeof(*t));
    if (!t)
        return;
    t->n = (int)n;
    t->vaddr = qemu_plugin_tb_vaddr(tb);
    if (hot_path) {
        pthread_mutex_lock(&out_lock);
        if (ntbs == tbs_cap) {
            tbs_cap = tbs_cap ? 2 * tbs_cap : 4096;
            all_tbs = realloc(all_tbs, tbs_cap * sizeof(*all_tbs));
        }
        if (all_tbs)
            all_tbs[ntbs++] = t;
        pthread_mutex_unlock(&out_lock);
    }
    uint64_t lastline = UINT64_MAX;
    for (size_t i = 0; i < n; i++) {
        struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
        char *dis = qemu_plugin_insn_disas(insn);
        int regs = 0;
        const int cls = dis ? classify(dis, &regs) : C_unknown;
        free(dis);
        int k;
        for (k = 0; k < t->ncls; k++)
            if (t->cls[k] == cls)
                break;
        if (k == t->ncls && t->ncls < 64)
            t->cls[t->ncls++] = (uint8_t)cls;
        if (k < 64)
            t->cnt[k]++;
        if (cls == C_ldm)
            t->extra_ldm += regs;
        else if (cls == C_stm)
            t->extra_stm += regs;
        else if (cls == C_vfp_ls)
            t->extra_vfp += regs;
        else if (cls == C_neon_ls)
            t->extra_neon += regs;
        const uint64_t a = qemu_plugin_insn_vaddr(insn);
        const uint64_t l0 = a >> line_shift, l1 = (a + qemu_plugin_insn_size(insn) - 1) >> line_shift;
        for (uint64_t l = l0; l <= l1; l++)
            if (l != lastline && t->nlines < 64) {
                t->lines[t->nlines++] = l;
                lastline = l;
            }
        if (cls == C_load || cls == C_store || cls == C_ldm || cls == C_stm || cls == C_vfp_ls ||
            cls == C_neon_ls || cls == C_unknown || cls == C_other) {
            InsnInfo *ii = malloc(sizeof(*ii));
            if (ii) {
                ii->cls = (uint8_t)cls;
                qemu_plugin_register_vcpu_mem_cb(insn, vcpu_mem, QEMU_PLUGIN_CB_NO_REGS,
                                                 QEMU_PLUGIN_MEM_RW, ii);
            }
        }
    }
    qemu_plugin_register_vcpu_tb_exec_cb(tb, vcpu_tb_exec, QEMU_PLUGIN_CB_NO_REGS, t);
}

/* -------------------------------------------------------------- events */

static void snapshot(const char *kind, unsigned int vi, uint64_t a, uint64_t b)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    const uint64_t t = (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
    pthread_mutex_lock(&out_lock);
    fprintf(out, "E %" PRIu64 " %s %u %" PRIu64 " %" PRIu64 " %" PRIu64 "\n", seq++, kind, vi, t, a,
            b);
    /* qemu_plugin_n_vcpus() is -1 in user mode: every slot that ran */
    for (int v = 0; v < MAX_VCPUS; v++) {
        if (!vcpus[v].c[C_tbs])
            continue;
        fprintf(out, "C %d", v);
        for (int k = 0; k < N_COUNTERS; k++)
            fprintf(out, " %" PRIu64, vcpus[v].c[k]);
        fputc('\n', out);
    }
    pthread_mutex_unlock(&out_lock);
}

static void drop_range(uint64_t lo, uint64_t hi)
{
    for (uint64_t l = lo >> line_shift; l <= (hi - 1) >> line_shift; l++) {
        cache_drop(&l2, l);
        for (int v = 0; v < MAX_VCPUS; v++)
            if (vcpus[v].l1d.tags)
                cache_drop(&vcpus[v].l1d, l);
    }
}

/* the device wrote [a, a + len) (or, with len 0, every region): its lines
 * leave every cache */
static void dma_write(uint64_t a, uint64_t len)
{
    pthread_mutex_lock(&l2_lock);
    if (len)
        drop_range(a, a + len);
    else
        for (int i = 0; i < ndma; i++)
            drop_range(dma[i].lo, dma[i].hi);
    pthread_mutex_unlock(&l2_lock);
}

static void vcpu_syscall(qemu_plugin_id_t id, unsigned int vi, int64_t num, uint64_t a1,
                         uint64_t a2, uint64_t a3, uint64_t a4, uint64_t a5, uint64_t a6,
                         uint64_t a7, uint64_t a8)
{
    (void)id;
    (void)a5;
    (void)a6;
    (void)a7;
    (void)a8;
    /* arm EABI: gettimeofday 78, clock_gettime 263, clock_gettime64 403 */
    /* the board answers the clock from the vDSO: not counted as a system call */
    if (num != ZT_A9_MARK_NR && num != 78 && num != 263 && num != 403)
        vcpus[vi % MAX_VCPUS].c[C_syscalls]++;
    if (num == 78 || num == 263 || num == 403) {
        snapshot("clk", vi, a1, 0);
    } else if (num == ZT_A9_MARK_NR && a1 == ZT_A9_MAGIC) {
        if (a2 == ZT_A9_DMA_REGION && ndma < MAX_DMA && a4) {
            dma[ndma].lo = a3;
            dma[ndma].hi = a3 + a4;
            ndma++;
        } else if (a2 == ZT_A9_DMA_WRITE) {
            dma_write(a3, a4);
        } else if (a2 == ZT_A9_RESET) {
            ndma = 0;
        }
        snapshot("mark", vi, a2, a3);
    }
}

static void vcpu_init(qemu_plugin_id_t id, unsigned int vi)
{
    (void)id;
    Vcpu *v = &vcpus[vi % MAX_VCPUS];
    if (!v->l1d.tags && (!cache_init(&v->l1i, l1_size, l1_assoc) ||
                         !cache_init(&v->l1d, l1_size, l1_assoc))) {
        fprintf(stderr, "a9prof: cannot allocate the L1 caches\n");
        abort();
    }
}

static void plugin_exit(qemu_plugin_id_t id, void *p)
{
    (void)id;
    (void)p;
    snapshot("exit", 0, 0, 0);
    fclose(out);
    if (hot_path) {
        FILE *h = fopen(hot_path, "w");
        if (!h) {
            perror(hot_path);
            return;
        }
        /* vaddr, instructions, executions, then the block's class counts */
        for (size_t i = 0; i < ntbs; i++) {
            const TbInfo *t = all_tbs[i];
            if (!t->execs)
                continue;
            fprintf(h, "%" PRIx64 " %d %" PRIu64, t->vaddr, t->n, t->execs);
            for (int k = 0; k < t->ncls; k++)
                fprintf(h, " %s=%u", counter_names[t->cls[k]], t->cnt[k]);
            fputc('\n', h);
        }
        fclose(h);
    }
}

static bool parse_int(const char *arg, const char *key, int *val)
{
    const size_t n = strlen(key);
    if (strncmp(arg, key, n) || arg[n] != '=')
        return false;
    char *end;
    const long x = strtol(arg + n + 1, &end, 0);
    if (*end || x <= 0) {
        fprintf(stderr, "a9prof: bad value in %s\n", arg);
        exit(1);
    }
    *val = (int)x;
    return true;
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc,
                                           char **argv)
{
    const char *path = NULL;
    if (strcmp(info->target_name, "arm")) {
        fprintf(stderr, "a9prof: classifies arm32 code only (target is %s)\n", info->target_name);
        return -1;
    }
    for (int i = 0; i < argc; i++) {
        if (!strncmp(argv[i], "out=", 4))
            path = argv[i] + 4;
        else if (!strncmp(argv[i], "hot=", 4))
            hot_path = argv[i] + 4;
        else if (!parse_int(argv[i], "l1size", &l1_size) &&
                 !parse_int(argv[i], "l1assoc", &l1_assoc) &&
                 !parse_int(argv[i], "l2size", &l2_size) &&
                 !parse_int(argv[i], "l2assoc", &l2_assoc) &&
                 !parse_int(argv[i], "line", &line_bytes)) {
            fprintf(stderr, "a9prof: unknown option %s (out=, l1size=, l1assoc=, l2size=, "
                            "l2assoc=, line=)\n",
                    argv[i]);
            return -1;
        }
    }
    if (!path) {
        fprintf(stderr, "a9prof: out=FILE is required\n");
        return -1;
    }
    line_shift = 0;
    while ((1 << line_shift) < line_bytes)
        line_shift++;
    if ((1 << line_shift) != line_bytes || !cache_init(&l2, l2_size, l2_assoc)) {
        fprintf(stderr, "a9prof: cache geometry must be powers of two\n");
        return -1;
    }
    Cache probe;
    if (!cache_init(&probe, l1_size, l1_assoc)) {
        fprintf(stderr, "a9prof: L1 geometry must be powers of two\n");
        return -1;
    }
    free(probe.tags);
    out = fopen(path, "w");
    if (!out) {
        perror(path);
        return -1;
    }
    fprintf(out, "H l1size=%d l1assoc=%d l2size=%d l2assoc=%d line=%d", l1_size, l1_assoc,
            l2_size, l2_assoc, line_bytes);
    for (int k = 0; k < N_COUNTERS; k++)
        fprintf(out, " %s", counter_names[k]);
    fputc('\n', out);
    qemu_plugin_register_vcpu_init_cb(id, vcpu_init);
    qemu_plugin_register_vcpu_tb_trans_cb(id, vcpu_tb_trans);
    qemu_plugin_register_vcpu_syscall_cb(id, vcpu_syscall);
    qemu_plugin_register_atexit_cb(id, plugin_exit, NULL);
    return 0;
}
