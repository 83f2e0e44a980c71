// insn_classes: a QEMU TCG plugin (qemu-aarch64 -plugin) that counts the guest instructions
// executed, by class, decoded from the A64 encoding, between marker instructions.
//
// Markers: the guest executes HINT #0x7a to open a segment and HINT #0x7b to close it
// (tests/budget/stage_marker.hpp). Both are unallocated hint encodings, which the
// architecture defines to execute as NOP, so the marked binary runs unchanged on hardware.
// Segments are numbered in the order they open; the caller names them (the probe opens one
// per stage, in its stage order). With mode=all the whole run is one segment.
//
// Counting: at translation every instruction of a translation block (TB) is classified
// once; the TB's class vector is added to the open segment by a per-TB execution
// callback. A marker ends its TB (the marker sits alone in a noinline function: the call
// starts a TB, the ret ends it), so a segment holds whole TBs; the marker function's two
// instructions of the closing marker are counted in the segment (a constant per segment).
// One guest thread: the probe is single-threaded (counts from several vCPUs would race).
//
// Arguments: out=FILE (default: stderr), mode=markers|all (default markers).
// Output: one line per segment, "segment N insns=T CLASS=COUNT ... load_uops=L
// store_uops=S", then "segments N".
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef INSN_CLASSES_DECODER_ONLY
#include <glib.h>
#include <qemu-plugin.h>

QEMU_PLUGIN_EXPORT int qemu_plugin_version = QEMU_PLUGIN_VERSION;
#endif

enum Cls {
  kIntAlu,     // I0/I1: add/sub/logic/move/compare/select, bitfield extract, branch-free
  kIntAluM,    // M: ALU with shift (not LSL <= 4) or extend, flag-setting logic+shift, BFM, CRC
  kIntMul,     // M: MUL/MADD W-form, SMULL/UMULL
  kIntMulX,    // M: MADD/MSUB X-form, SMULH/UMULH
  kIntDiv,     // M: SDIV/UDIV
  kNeonAlu,    // F0/F1: ASIMD/FP arithmetic, logic, compare, shift, permute, convert, moves
  kNeonFpMul,  // F0/F1: FP multiply, FMA (scalar and vector)
  kNeonMulD,   // F0: ASIMD integer multiply/MAC, 64-bit, and the long forms (SMULL/SMLAL)
  kNeonMulQ,   // F0: ASIMD integer multiply/MAC, 128-bit (MUL/MLA/MLS/SQDMULH .16B/.8H/.4S)
  kNeonAccD,   // F1: ASIMD accumulate (SADALP/UADALP, SABA/UABA), 64-bit
  kNeonAccQ,   // F1: the same, 128-bit
  kLoad,       // L: load to general registers (incl. literal, exclusive, atomics, PRFM)
  kLoadVec,    // L: load to SIMD&FP registers
  kStore,      // S: store from general registers
  kStoreVec,   // S: store from SIMD&FP registers
  kBranch,     // B: B, BL, B.cond, CBZ/CBNZ, TBZ/TBNZ, BR/BLR/RET
  kOther,      // system, hints, barriers, SVC, unallocated
  kClsCount
};
static const char* const kClsName[kClsCount] = {
    "int_alu",     "int_alu_m",  "int_mul",    "int_mul_x",  "int_div",    "neon_alu",
    "neon_fp_mul", "neon_mul_d", "neon_mul_q", "neon_acc_d", "neon_acc_q", "load",
    "load_vec",    "store",      "store_vec",  "branch",     "other"};

enum { kUopsLoad = kClsCount, kUopsStore, kVecLen };

#define MARK_BEGIN 0xD5032F5Fu  // HINT #0x7a
#define MARK_END 0xD5032F7Fu    // HINT #0x7b

typedef struct {
  uint64_t v[kVecLen];
} Vec;

typedef struct {
  Vec counts;  // the TB's instructions by class, plus load/store micro-ops
  int mark;    // 0: none, 1: the TB holds a begin marker, 2: an end marker
} TbInfo;

static inline uint32_t bits(uint32_t x, int hi, int lo) {
  return (x >> lo) & ((1u << (hi - lo + 1)) - 1u);
}

// Load/store: class and micro-ops on the L or S pipe (a 128-bit store or a pair is more
// than one; the guide's store pair and Q-form store rates).
static void classify_ldst(uint32_t x, Vec* v) {
  const int vec = (int)bits(x, 26, 26);
  int load = (int)bits(x, 22, 22);
  int uops = 1;
  if (bits(x, 29, 27) == 3 && bits(x, 24, 24) == 0) {
    load = 1;                         // load literal
  } else if (bits(x, 29, 27) == 5) {  // pair
    uops = 2;
    if (vec && bits(x, 31, 30) == 2) uops = load ? 2 : 4;  // Q pair
  } else if (bits(x, 29, 27) == 7) {                       // single register
    if (!vec && bits(x, 24, 24) == 0 && bits(x, 21, 21) == 1 && bits(x, 11, 10) == 0) {
      load = 1;  // atomic memory operation (LDADD, SWP, ...): reads the old value
    } else if (!vec) {
      load = bits(x, 23, 22) != 0;
    } else if (bits(x, 31, 30) == 0 && bits(x, 23, 23) == 1 && !load) {
      uops = 2;  // STR Qt
    }
  } else if (bits(x, 31, 31) == 0 && bits(x, 29, 25) == 0x06) {  // SIMD structures
    const int q = (int)bits(x, 30, 30);
    int regs = 1;
    if (bits(x, 24, 24) == 0) {  // multiple structures (single structure: one register)
      switch (bits(x, 15, 12)) {
        case 0x0:
        case 0x2:
          regs = 4;
          break;
        case 0x4:
        case 0x6:
          regs = 3;
          break;
        case 0x8:
        case 0xA:
          regs = 2;
          break;
        default:
          regs = 1;
          break;
      }
    }
    uops = regs * ((q && !load) ? 2 : 1);
  }
  if (load) {
    v->v[vec ? kLoadVec : kLoad] += 1;
    v->v[kUopsLoad] += (uint64_t)uops;
  } else {
    v->v[vec ? kStoreVec : kStore] += 1;
    v->v[kUopsStore] += (uint64_t)uops;
  }
}

static int classify_dp_reg(uint32_t x) {
  if ((x & 0x1F000000u) == 0x1B000000u) {  // 3-source
    const uint32_t op31 = bits(x, 23, 21);
    if (op31 == 2 || op31 == 6) return kIntMulX;  // SMULH, UMULH
    if (op31 == 0 && bits(x, 31, 31)) return kIntMulX;
    return kIntMul;
  }
  if ((x & 0x5FE00000u) == 0x1AC00000u) {  // 2-source
    const uint32_t op = bits(x, 15, 10);
    if (op == 2 || op == 3) return kIntDiv;
    if ((op & 0x38) == 0x10) return kIntAluM;  // CRC32
    return kIntAlu;
  }
  if ((x & 0x1F200000u) == 0x0B000000u) {  // add/sub shifted register
    const uint32_t shift = bits(x, 23, 22);
    const uint32_t amount = bits(x, 15, 10);
    if (amount == 0 || (shift == 0 && amount <= 4)) return kIntAlu;
    return kIntAluM;
  }
  if ((x & 0x1F200000u) == 0x0B200000u) return kIntAluM;                // add/sub extended register
  if ((x & 0x1F000000u) == 0x0A000000u) {                               // logical shifted register
    if (bits(x, 30, 29) == 3 && bits(x, 15, 10) != 0) return kIntAluM;  // ANDS/BICS, shift
    return kIntAlu;
  }
  return kIntAlu;  // with carry, conditional compare/select, 1-source
}

// Advanced SIMD (vector or scalar) encodings of the multiply and accumulate classes; -1:
// not one of the groups decoded here. qv: a 128-bit vector form.
static int classify_advsimd(uint32_t x, int qv, int u) {
  // three same (vector and scalar): bits 28:24 = x1110, bit 21 = 1, bit 10 = 1
  if (bits(x, 27, 24) == 0xE && bits(x, 21, 21) && bits(x, 10, 10)) {
    const uint32_t op = bits(x, 15, 11);
    if (op == 0x12 || op == 0x16 || (op == 0x13 && !u)) return qv ? kNeonMulQ : kNeonMulD;
    if (op == 0x0F) return qv ? kNeonAccQ : kNeonAccD;  // SABA/UABA
    if (op == 0x19 || op == 0x1B) return kNeonFpMul;    // FMLA/FMLS, FMUL, FMULX
    return kNeonAlu;
  }
  // three different: bits 28:24 = x1110, bit 21 = 1, bits 11:10 = 00
  if (bits(x, 27, 24) == 0xE && bits(x, 21, 21) && bits(x, 11, 10) == 0) {
    const uint32_t op = bits(x, 15, 12);
    if (op >= 0x8 && op != 0xF) return kNeonMulD;  // [SU]ML[AS]L, [SU]MULL, SQDM*, PMULL
    if (op == 0x5) return kNeonAccD;               // SABAL/UABAL
    return kNeonAlu;
  }
  // two-register misc: bits 21:17 = 10000, bits 11:10 = 10
  if (bits(x, 27, 24) == 0xE && bits(x, 21, 17) == 0x10 && bits(x, 11, 10) == 2) {
    if (bits(x, 16, 12) == 0x06) return qv ? kNeonAccQ : kNeonAccD;  // [SU]ADALP
    return kNeonAlu;
  }
  // by element: bits 28:24 = x1111, bit 10 = 0
  if (bits(x, 27, 24) == 0xF && bits(x, 10, 10) == 0) {
    const uint32_t op = bits(x, 15, 12);
    if (op == 0x1 || op == 0x5 || op == 0x9) return kNeonFpMul;
    if (op == 0x2 || op == 0x6 || op == 0xA || op == 0x3 || op == 0x7 || op == 0xB)
      return kNeonMulD;  // long forms
    if ((op == 0x0 && u) || (op == 0x4 && u) || (op == 0x8 && !u) || op == 0xC || op == 0xD)
      return qv ? kNeonMulQ : kNeonMulD;
    return kNeonAlu;
  }
  return -1;
}

static int classify_simd(uint32_t x) {
  const int q = (int)bits(x, 30, 30);
  const int u = (int)bits(x, 29, 29);
  const int vector = bits(x, 31, 31) == 0 && bits(x, 28, 28) == 0;
  const int scalar = bits(x, 31, 30) == 1 && bits(x, 28, 28) == 1;
  if (vector || scalar) {
    const int c = classify_advsimd(x, q && vector, u);
    if (c >= 0) return c;
  }
  // scalar FP data processing 2-source (FMUL, FNMUL) and 3-source (FMADD ...)
  if ((x & 0x5F200C00u) == 0x1E200800u && (bits(x, 15, 12) == 0 || bits(x, 15, 12) == 8))
    return kNeonFpMul;
  if ((x & 0x5F000000u) == 0x1F000000u) return kNeonFpMul;
  return kNeonAlu;
}

static int classify_branch_sys(uint32_t x) {
  if ((x & 0x7C000000u) == 0x14000000u) return kBranch;  // B, BL
  if ((x & 0x7E000000u) == 0x34000000u) return kBranch;  // CBZ, CBNZ
  if ((x & 0x7E000000u) == 0x36000000u) return kBranch;  // TBZ, TBNZ
  if ((x & 0xFF000010u) == 0x54000000u) return kBranch;  // B.cond
  if ((x & 0xFE000000u) == 0xD6000000u) return kBranch;  // BR, BLR, RET
  return kOther;
}

static void classify(uint32_t x, Vec* v) {
  const uint32_t op0 = bits(x, 28, 25);
  if ((op0 & 0xE) == 0x8) {
    // data processing, immediate; BFM (bitfield insert) runs on M
    const int bfm = bits(x, 28, 23) == 0x26 && bits(x, 30, 29) == 1;
    v->v[bfm ? kIntAluM : kIntAlu] += 1;
  } else if ((op0 & 0xE) == 0xA) {
    v->v[classify_branch_sys(x)] += 1;
  } else if ((op0 & 0x5) == 0x4) {
    classify_ldst(x, v);
  } else if ((op0 & 0x7) == 0x5) {
    v->v[classify_dp_reg(x)] += 1;
  } else if ((op0 & 0x7) == 0x7) {
    v->v[classify_simd(x)] += 1;
  } else {
    v->v[kOther] += 1;
  }
}

#ifndef INSN_CLASSES_DECODER_ONLY
static GPtrArray* g_segments;  // Vec*, in opening order
static Vec* g_open;            // the open segment, or NULL
static FILE* g_out;
static int g_all;

static void add_to(Vec* dst, const Vec* src) {
  for (int i = 0; i < kVecLen; ++i)
    dst->v[i] += src->v[i];
}

static void open_segment(void) {
  g_open = g_new0(Vec, 1);
  g_ptr_array_add(g_segments, g_open);
}

static void tb_exec(unsigned int vcpu_index, void* udata) {
  (void)vcpu_index;
  const TbInfo* tb = udata;
  if (tb->mark == 1 && !g_all) open_segment();
  if (g_open != NULL) add_to(g_open, &tb->counts);
  if (tb->mark == 2 && !g_all) g_open = NULL;
}

static void tb_trans(qemu_plugin_id_t id, struct qemu_plugin_tb* tb) {
  (void)id;
  TbInfo* info = g_new0(TbInfo, 1);  // kept for the run: TBs are retranslated rarely
  const size_t n = qemu_plugin_tb_n_insns(tb);
  for (size_t i = 0; i < n; ++i) {
    const struct qemu_plugin_insn* insn = qemu_plugin_tb_get_insn(tb, i);
    uint32_t x = 0;
    memcpy(&x, qemu_plugin_insn_data(insn), sizeof x);
    if (x == MARK_BEGIN) info->mark = 1;
    if (x == MARK_END) info->mark = 2;
    classify(x, &info->counts);
  }
  if (info->mark == 1) memset(&info->counts, 0, sizeof info->counts);  // not in a segment
  qemu_plugin_register_vcpu_tb_exec_cb(tb, tb_exec, QEMU_PLUGIN_CB_NO_REGS, info);
}

static void at_exit(qemu_plugin_id_t id, void* p) {
  (void)id;
  (void)p;
  for (guint s = 0; s < g_segments->len; ++s) {
    const Vec* v = g_ptr_array_index(g_segments, s);
    uint64_t total = 0;
    for (int i = 0; i < kClsCount; ++i)
      total += v->v[i];
    fprintf(g_out, "segment %u insns=%" PRIu64, s, total);
    for (int i = 0; i < kClsCount; ++i)
      fprintf(g_out, " %s=%" PRIu64, kClsName[i], v->v[i]);
    fprintf(g_out, " load_uops=%" PRIu64 " store_uops=%" PRIu64 "\n", v->v[kUopsLoad],
            v->v[kUopsStore]);
  }
  fprintf(g_out, "segments %u\n", g_segments->len);
  if (g_out != stderr) fclose(g_out);
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t* info, int argc,
                                           char** argv) {
  if (strcmp(info->target_name, "aarch64") != 0) {
    fprintf(stderr, "insn_classes: aarch64 guests only, not %s\n", info->target_name);
    return -1;
  }
  g_out = stderr;
  for (int i = 0; i < argc; ++i) {
    if (strncmp(argv[i], "out=", 4) == 0) {
      g_out = fopen(argv[i] + 4, "w");
      if (g_out == NULL) {
        fprintf(stderr, "insn_classes: cannot write %s\n", argv[i] + 4);
        return -1;
      }
    } else if (strcmp(argv[i], "mode=all") == 0) {
      g_all = 1;
    } else if (strcmp(argv[i], "mode=markers") != 0) {
      fprintf(stderr, "insn_classes: unknown argument %s\n", argv[i]);
      return -1;
    }
  }
  g_segments = g_ptr_array_new();
  if (g_all) open_segment();
  qemu_plugin_register_vcpu_tb_trans_cb(id, tb_trans);
  qemu_plugin_register_atexit_cb(id, at_exit, NULL);
  return 0;
}
#endif  // INSN_CLASSES_DECODER_ONLY
