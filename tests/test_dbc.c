/* DBC reader and codec (lib/io/dbc.c, dbc_codec.c) and the project frames
 * (lib/io/bcframes.c, sim-feeds/can/brakecurve.dbc).
 *
 * Expected raw values are worked out bit by bit in the comments from the
 * DBC conventions: Intel "@1" start = LSB, bits upwards; Motorola "@0"
 * start = MSB, bits downwards in a byte, then on to bit 7 of the next byte.
 * Physical values are exact in binary unless a tolerance is stated. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "bc_assert.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/bcframes.h"
#include "io/candump.h"
#include "io/dbc.h"
#include "io/dbc_internal.h"

#define SHIPPED_DBC BC_SOURCE_DIR "/sim-feeds/can/brakecurve.dbc"

static bc_dbc *load(const char *text)
{
    bc_dbc *db = malloc(sizeof *db);
    char err[256];
    assert_non_null(db);
    int rc = bc_dbc_parse(text, strlen(text), "t.dbc", db, err, sizeof err);
    if (rc != 0)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
    return db;
}

static const bc_dbc_signal *sig(const bc_dbc *db, uint32_t id, const char *name)
{
    const bc_dbc_message *m;
    const bc_dbc_signal *s;
    assert_int_equal(bc_dbc_message_find(db, id, &m), 0);
    assert_int_equal(bc_dbc_signal_find(db, m, name, &s), 0);
    return s;
}

static double dec(const bc_dbc *db, uint32_t id, const char *name, const uint8_t *d)
{
    double v;
    assert_int_equal(bc_dbc_signal_decode(sig(db, id, name), d, 8, &v), 0);
    return v;
}

#define LAYOUT                                                                                     \
    "BO_ 100 Layout: 8 Vector__XXX\n"                                                              \
    " SG_ IntelA : 4|12@1+ (1,0) [0|0] \"\" Vector__XXX\n"                                         \
    " SG_ MotoB : 23|16@0+ (1,0) [0|0] \"\" Vector__XXX\n"                                         \
    " SG_ MotoC : 35|12@0+ (1,0) [0|0] \"\" Vector__XXX\n"                                         \
    " SG_ MotoD : 52|8@0+ (1,0) [0|0] \"\" Vector__XXX\n"

static void intel_and_motorola_bits_follow_the_dbc_start_bit_convention(void **state)
{
    (void)state;
    bc_dbc *db = load(LAYOUT);
    static const uint8_t d[8] = {0x21, 0x43, 0x65, 0x87, 0xA9, 0xCB, 0xED, 0x0F};
    /* IntelA, bits 4..15: the high nibble of byte 0 (2) is the LSB nibble,
     * byte 1 (0x43) the next 8 bits: 0x432 */
    assert_near(dec(db, 100, "IntelA", d), 0x432, 0);
    /* MotoB, MSB byte 2 bit 7, 16 bits: byte 2 then byte 3, 0x6587 */
    assert_near(dec(db, 100, "MotoB", d), 0x6587, 0);
    /* MotoC, MSB byte 4 bit 3: byte 4 bits 3..0 (0x9), then byte 5 (0xCB): 0x9CB */
    assert_near(dec(db, 100, "MotoC", d), 0x9CB, 0);
    /* MotoD, MSB byte 6 bit 4: 0xED bits 4..0 = 01101, 0x0F bits 7..5 = 000: 0x68 */
    assert_near(dec(db, 100, "MotoD", d), 0x68, 0);
    free(db);
}

static void signed_values_are_twos_complement_then_scaled(void **state)
{
    (void)state;
    bc_dbc *db = load("BO_ 101 Signed: 8 X\n"
                      " SG_ S8 : 0|8@1- (1,0) [0|0] \"\" X\n"
                      " SG_ S12 : 8|12@1- (0.5,-10) [0|0] \"\" X\n"
                      " SG_ U4 : 20|4@1+ (2,1) [0|0] \"\" X\n"
                      " SG_ SM : 39|16@0- (0.01,0) [0|0] \"\" X\n"
                      " SG_ S1 : 48|1@1- (1,0) [0|0] \"\" X\n");
    static const uint8_t d[8] = {0xFF, 0x00, 0x38, 0x00, 0xFF, 0x38, 0x01, 0x00};
    assert_near(dec(db, 101, "S8", d), -1, 0);
    /* S12 bits 8..19 = byte 1 (0x00) and the low nibble of byte 2 (8):
     * raw 0x800 = -2048; -2048 * 0.5 - 10 = -1034 */
    assert_near(dec(db, 101, "S12", d), -1034, 0);
    /* U4 = high nibble of byte 2 = 3: 3 * 2 + 1 */
    assert_near(dec(db, 101, "U4", d), 7, 0);
    /* SM: bytes 4, 5 big-endian, 0xFF38 = -200, times 0.01 (1 ulp) */
    assert_near(dec(db, 101, "SM", d), -2.0, 1e-15);
    /* a 1-bit signed signal holds 0 or -1 */
    assert_near(dec(db, 101, "S1", d), -1, 0);
    free(db);
}

static void sixty_four_bit_and_float_signals(void **state)
{
    (void)state;
    bc_dbc *db = load("BO_ 102 Wide: 8 X\n SG_ U64 : 0|64@1+ (1,0) [0|0] \"\" X\n"
                      "BO_ 103 WideM: 8 X\n SG_ S64 : 7|64@0- (1,0) [0|0] \"\" X\n"
                      "BO_ 104 F32: 8 X\n SG_ FI : 0|32@1- (1,0) [0|0] \"\" X\n"
                      " SG_ FM : 39|32@0- (2,1) [0|0] \"\" X\n"
                      "BO_ 105 F64: 8 X\n SG_ D : 0|64@1- (1,0) [0|0] \"\" X\n"
                      "SIG_VALTYPE_ 104 FI : 1;\nSIG_VALTYPE_ 104 FM : 1;\n"
                      "SIG_VALTYPE_ 105 D : 2;\n");
    uint8_t ff[8], min[8] = {0x80};
    memset(ff, 0xFF, sizeof ff);
    assert_near(dec(db, 102, "U64", ff), 18446744073709551615.0, 0);
    assert_near(dec(db, 103, "S64", ff), -1, 0);
    assert_near(dec(db, 103, "S64", min), -9223372036854775808.0, 0);
    /* 1.5f = 0x3FC00000: little-endian at byte 0, big-endian at byte 4;
     * FM = 1.5 * 2 + 1 */
    static const uint8_t f[8] = {0x00, 0x00, 0xC0, 0x3F, 0x3F, 0xC0, 0x00, 0x00};
    assert_int_equal(sig(db, 104, "FI")->value_type, BC_DBC_FLOAT32);
    assert_near(dec(db, 104, "FI", f), 1.5, 0);
    assert_near(dec(db, 104, "FM", f), 4.0, 0);
    /* -2.25 = 0xC002000000000000, little-endian */
    static const uint8_t g[8] = {0, 0, 0, 0, 0, 0, 0x02, 0xC0};
    assert_near(dec(db, 105, "D", g), -2.25, 0);
    uint8_t out[8] = {0};
    assert_int_equal(bc_dbc_signal_encode(sig(db, 104, "FM"), 4.0, out, 8), 0);
    assert_memory_equal(out + 4, f + 4, 4);
    assert_int_equal(bc_dbc_signal_encode(sig(db, 105, "D"), -2.25, out, 8), 0);
    assert_memory_equal(out, g, 8);
    assert_int_equal(bc_dbc_signal_encode(sig(db, 104, "FI"), 1e300, out, 8), -ERANGE);
    assert_near(dec(db, 104, "FI", out), 3.4028234663852886e38, 0); /* FLT_MAX */
    free(db);
}

/* cantools' tests/files/dbc/motohawk.dbc and its examples/hello_world.py:
 * {Temperature 250.1, AverageRadius 3.2, Enable 1} encodes to
 * c001400000000000. */
#define MOTOHAWK                                                                                   \
    "VERSION \"1.0\"\n\n\nNS_ : \n\tNS_DESC_\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\tCAT_DEF_\n"       \
    "\tCAT_\n\tFILTER\n\tBA_DEF_DEF_\n\tEV_DATA_\n\tENVVAR_DATA_\n\tSGTYPE_\n\tSGTYPE_VAL_\n"      \
    "\tBA_DEF_SGTYPE_\n\tBA_SGTYPE_\n\tSIG_TYPE_REF_\n\tVAL_TABLE_\n\tSIG_GROUP_\n"                \
    "\tSIG_VALTYPE_\n\tSIGTYPE_VALTYPE_\n\tBO_TX_BU_\n\tBA_DEF_REL_\n\tBA_REL_\n"                  \
    "\tBA_DEF_DEF_REL_\n\tBU_SG_REL_\n\tBU_EV_REL_\n\tBU_BO_REL_\n\tSG_MUL_VAL_\n\nBS_:\n\n"       \
    "BU_: PCM1 FOO\n\n\nBO_ 496 ExampleMessage: 8 PCM1\n"                                          \
    " SG_ Temperature : 0|12@0- (0.01,250) [229.52|270.47] \"degK\"  PCM1,FOO\n"                   \
    " SG_ AverageRadius : 6|6@0+ (0.1,0) [0|5] \"m\" Vector__XXX\n"                                \
    " SG_ Enable : 7|1@0+ (1,0) [0|0] \"-\" Vector__XXX\n\n\n\n"                                   \
    "CM_ BO_ 496 \"Example message used as template in MotoHawk models.\";\n\n\n\n"                \
    "VAL_ 496 Enable 0 \"Disabled\" 1 \"Enabled\" ;\n\n"

static void cantools_motohawk_example_encodes_and_decodes(void **state)
{
    (void)state;
    bc_dbc *db = load(MOTOHAWK);
    const bc_dbc_message *m;
    assert_int_equal(bc_dbc_message_find_name(db, "ExampleMessage", &m), 0);
    assert_int_equal(m->can_id, 0x1F0);
    assert_string_equal(m->sender, "PCM1");
    assert_string_equal(sig(db, 496, "Temperature")->unit, "degK");
    uint8_t d[8] = {0};
    assert_int_equal(bc_dbc_signal_encode(sig(db, 496, "Temperature"), 250.1, d, 8), 0);
    assert_int_equal(bc_dbc_signal_encode(sig(db, 496, "AverageRadius"), 3.2, d, 8), 0);
    assert_int_equal(bc_dbc_signal_encode(sig(db, 496, "Enable"), 1, d, 8), 0);
    static const uint8_t want[8] = {0xC0, 0x01, 0x40, 0, 0, 0, 0, 0};
    assert_memory_equal(d, want, 8);
    double v[3];
    uint64_t active;
    assert_int_equal(bc_dbc_message_decode(db, m, d, 8, v, &active), 0);
    assert_int_equal(active, 7);
    assert_near(v[0], 250.1, 1e-9); /* raw 10 * 0.01 + 250 */
    assert_near(v[1], 3.2, 1e-12);
    assert_near(v[2], 1, 0);
    /* the minimum, 229.52 = raw -2048 = 0x800: only the MSB, byte 0 bit 0 */
    memset(d, 0, sizeof d);
    assert_int_equal(bc_dbc_signal_encode(sig(db, 496, "Temperature"), 229.52, d, 8), 0);
    static const uint8_t low[8] = {0x01, 0, 0, 0, 0, 0, 0, 0};
    assert_memory_equal(d, low, 8);
    free(db);
}

static void encode_then_decode_round_trips_every_layout(void **state)
{
    (void)state;
    bc_dbc *db = load(LAYOUT "BO_ 101 Signed: 8 X\n"
                             " SG_ S8 : 0|8@1- (1,0) [0|0] \"\" X\n"
                             " SG_ S12 : 8|12@1- (0.5,-10) [0|0] \"\" X\n"
                             " SG_ SM : 39|16@0- (0.01,0) [0|0] \"\" X\n"
                             " SG_ M13 : 53|13@0- (0.25,3) [0|0] \"\" X\n");
    uint64_t seed = 7;
    for (int it = 0; it < 2000; it++) {
        for (size_t k = 0; k < db->n_signals; k++) {
            const bc_dbc_signal *s = &db->signals[k];
            seed = seed * 6364136223846793005u + 1442695040888963407u;
            double span = (double)(UINT64_C(1) << s->length_bits);
            double u = (double)(seed >> 11) / 9007199254740992.0; /* [0, 1) */
            double raw = s->is_signed ? (u - 0.5) * span : u * span;
            double phys = raw * s->factor + s->offset, back;
            uint8_t d[8];
            memset(d, (int)(seed & 0xFF), sizeof d);
            uint8_t before[8];
            memcpy(before, d, 8);
            int rc = bc_dbc_signal_encode(s, phys, d, 8);
            assert_true(rc == 0 || rc == -ERANGE); /* the top value may round up */
            assert_int_equal(bc_dbc_signal_decode(s, d, 8, &back), 0);
            assert_near(back, phys, rc == 0 ? 0.5 * s->factor + 1e-9 : 1.0 * s->factor + 1e-9);
            /* the other bits are left alone */
            uint64_t mask[8];
            bc__dbc_signal_mask(s, mask);
            for (unsigned b = 0; b < 64; b++)
                if (!(mask[0] >> b & 1))
                    assert_int_equal(d[b / 8] >> (b % 8) & 1, before[b / 8] >> (b % 8) & 1);
        }
    }
    free(db);
}

static void encode_saturates_at_the_raw_range_and_says_so(void **state)
{
    (void)state;
    bc_dbc *db = load("BO_ 1 M: 8 X\n SG_ U : 0|8@1+ (1,0) [0|200] \"\" X\n"
                      " SG_ S : 8|8@1- (1,0) [0|0] \"\" X\n"
                      " SG_ O : 16|8@1+ (0.5,-20) [0|0] \"\" X\n");
    const bc_dbc_signal *u = sig(db, 1, "U"), *s = sig(db, 1, "S"), *o = sig(db, 1, "O");
    uint8_t d[8] = {0};
    double v;
    assert_int_equal(bc_dbc_signal_encode(u, 300, d, 8), -ERANGE);
    assert_int_equal(d[0], 255);
    assert_int_equal(bc_dbc_signal_encode(u, -1, d, 8), -ERANGE);
    assert_int_equal(d[0], 0);
    assert_int_equal(bc_dbc_signal_encode(s, -200, d, 8), -ERANGE);
    assert_int_equal(d[1], 0x80);
    assert_int_equal(bc_dbc_signal_encode(s, INFINITY, d, 8), -ERANGE);
    assert_int_equal(d[1], 0x7F);
    /* O: raw 0..255 is -20..107.5 */
    assert_int_equal(bc_dbc_signal_encode(o, 107.5, d, 8), 0);
    assert_int_equal(d[2], 255);
    assert_int_equal(bc_dbc_signal_encode(o, 107.8, d, 8), -ERANGE);
    assert_int_equal(bc_dbc_signal_encode(o, -20.2, d, 8), 0); /* rounds to raw 0 */
    assert_int_equal(bc_dbc_signal_decode(o, d, 8, &v), 0);
    assert_near(v, -20, 0);
    d[0] = 0x11;
    assert_int_equal(bc_dbc_signal_encode(u, NAN, d, 8), -EINVAL);
    assert_int_equal(d[0], 0x11); /* NaN: nothing written */
    assert_int_equal(bc_dbc_signal_encode(u, 1, d, 0), -EMSGSIZE);
    assert_int_equal(bc_dbc_signal_encode_raw(s, -128, d, 8), 0);
    assert_int_equal(bc_dbc_signal_encode_raw(s, 128, d, 8), -ERANGE);
    assert_int_equal(bc_dbc_signal_encode_raw(u, -1, d, 8), -ERANGE);
    assert_int_equal(d[1], 0x80);
    assert_true(bc_dbc_signal_in_range(u, 200));
    assert_false(bc_dbc_signal_in_range(u, 201));
    assert_true(bc_dbc_signal_in_range(s, -1000)); /* [0|0]: no range given */
    free(db);
}

static void multiplexed_signals_follow_the_multiplexor(void **state)
{
    (void)state;
    bc_dbc *db = load("BO_ 200 Muxed: 8 X\n"
                      " SG_ Mux M : 0|8@1+ (1,0) [0|0] \"\" X\n"
                      " SG_ Always : 8|8@1+ (1,0) [0|0] \"\" X\n"
                      " SG_ A0 m0 : 16|16@1+ (1,0) [0|0] \"\" X\n"
                      " SG_ A1 m1 : 16|16@1- (0.1,0) [0|0] \"\" X\n"
                      " SG_ B1 m1 : 32|8@1+ (1,0) [0|0] \"\" X\n");
    const bc_dbc_message *m;
    assert_int_equal(bc_dbc_message_find(db, 200, &m), 0);
    assert_int_equal(m->mux_signal, 0);
    uint8_t d[8] = {1, 7, 0x9C, 0xFF, 5, 0, 0, 0};
    double v[5];
    uint64_t active;
    assert_int_equal(bc_dbc_message_decode(db, m, d, 8, v, &active), 0);
    assert_int_equal(active, 0x1B);  /* Mux, Always, A1, B1 */
    assert_near(v[3], -10.0, 1e-12); /* 0xFF9C = -100, times 0.1 */
    assert_near(v[4], 5, 0);
    assert_near(v[2], 0, 0);
    d[0] = 0;
    assert_int_equal(bc_dbc_message_decode(db, m, d, 8, v, &active), 0);
    assert_int_equal(active, 0x07);
    assert_near(v[2], 0xFF9C, 0);
    d[0] = 2;
    assert_int_equal(bc_dbc_message_decode(db, m, d, 8, v, &active), 0);
    assert_int_equal(active, 0x03);
    v[0] = 42;
    assert_int_equal(bc_dbc_message_decode(db, m, d, 7, v, &active), -EMSGSIZE);
    assert_near(v[0], 42, 0); /* untouched */
    free(db);
}

static void extended_multiplexing_is_parsed_and_reported_unsupported(void **state)
{
    (void)state;
    bc_dbc *db = load("BO_ 201 ExtMux: 8 X\n"
                      " SG_ Mux1 M : 0|8@1+ (1,0) [0|0] \"\" X\n"
                      " SG_ Mux2 m1M : 8|8@1+ (1,0) [0|0] \"\" X\n"
                      " SG_ Sig m2 : 16|8@1+ (1,0) [0|0] \"\" X\n"
                      "BO_ 202 Plain: 8 X\n SG_ P : 0|8@1+ (1,0) [0|0] \"\" X\n"
                      "BO_ 203 Mul: 8 X\n SG_ Q M : 0|8@1+ (1,0) [0|0] \"\" X\n"
                      " SG_ R m1 : 8|8@1+ (1,0) [0|0] \"\" X\n"
                      "SG_MUL_VAL_ 201 Mux2 Mux1 1-1;\nSG_MUL_VAL_ 201 Sig Mux2 2-2;\n"
                      "SG_MUL_VAL_ 203 R Q 1-3, 5-5;\n");
    const bc_dbc_message *m;
    uint8_t d[8] = {1, 2, 3};
    double v[3];
    uint64_t active;
    assert_int_equal(bc_dbc_message_find(db, 201, &m), 0);
    assert_non_null(m->unsupported);
    assert_non_null(strstr(m->unsupported, "extended multiplexing"));
    assert_int_equal(bc_dbc_message_decode(db, m, d, 8, v, &active), -EOPNOTSUPP);
    assert_int_equal(bc_dbc_message_find(db, 203, &m), 0);
    assert_non_null(strstr(m->unsupported, "SG_MUL_VAL_"));
    assert_int_equal(bc_dbc_message_find(db, 202, &m), 0);
    assert_null(m->unsupported);
    assert_int_equal(bc_dbc_message_decode(db, m, d, 8, v, &active), 0);
    assert_near(v[0], 1, 0);
    free(db);
}

static void extended_ids_have_bit_31_and_lookups_follow_linux_ids(void **state)
{
    (void)state;
    /* J1939 EEC1 as CANdb++ writes it: 2364540158 = 0x8CF004FE */
    bc_dbc *db = load("BO_ 2364540158 EEC1: 8 Vector__XXX\n"
                      " SG_ EngineSpeed : 24|16@1+ (0.125,0) [0|8031.875] \"rpm\" Vector__XXX\n"
                      "BO_ 1 Std: 1 Vector__XXX\n");
    const bc_dbc_message *m = NULL;
    assert_int_equal(bc_dbc_message_find(db, BC_CAN_EFF_FLAG | 0x0CF004FEu, &m), 0);
    assert_string_equal(m->name, "EEC1");
    static const uint8_t d[8] = {0, 0, 0, 0x20, 0x1C, 0, 0, 0};
    assert_near(dec(db, BC_CAN_EFF_FLAG | 0x0CF004FEu, "EngineSpeed", d), 900, 0); /* 0x1C20/8 */
    assert_int_equal(bc_dbc_message_find(db, 0x0CF004FEu, &m), -ENOENT); /* 11-bit id: no */
    assert_int_equal(bc_dbc_message_find(db, 1 | BC_CAN_RTR_FLAG, &m), 0);
    assert_string_equal(m->name, "Std");
    assert_int_equal(bc_dbc_message_find(db, 1 | BC_CAN_ERR_FLAG, &m), -ENOENT);
    assert_int_equal(bc_dbc_message_find_name(db, "Nope", &m), -ENOENT);
    const bc_dbc_signal *s = NULL;
    assert_int_equal(bc_dbc_signal_find(db, m, "EngineSpeed", &s), -ENOENT);
    assert_null(s);
    free(db);
}

/* What CANdb++ writes around the messages: all of it must pass. */
static void vector_style_file_with_every_section_loads(void **state)
{
    (void)state;
    bc_dbc *db =
        load("\xEF\xBB\xBFVERSION \"\"\n\n\nNS_ : \n\tNS_DESC_\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n"
             "\tSG_MUL_VAL_\n\nBS_:\n\nBU_: ECU1 ECU2\n\n\n"
             "VAL_TABLE_ OnOff 1 \"On\" 0 \"Off\" ;\n\n\n"
             "BO_ 1234 Msg1: 8 ECU1\n"
             " SG_ Sig1 : 0|8@1+ (1,0) [0|255] \"\" ECU2\n"
             " SG_ Sig2 : 15|8@0- (1,-40) [-168|87] \"\xC2\xB0"
             "C\" ECU1,ECU2\n\n"
             "BO_TX_BU_ 1234 : ECU1,ECU2;\n\n"
             "BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX\n"
             " SG_ Orphan : 0|8@1+ (1,0) [0|0] \"\" Vector__XXX\n\n"
             "EV_ EnvVar1: 0 [0|100] \"\" 0 1 DUMMY_NODE_VECTOR0 Vector__XXX;\n"
             "CM_ \"Database comment\nspanning two lines; with a semicolon and \\\"quotes\\\"\";\n"
             "CM_ BO_ 1234 \"Message comment\";\n"
             "CM_ SG_ 1234 Sig1 \"Signal; comment\";\n"
             "BA_DEF_ SG_ \"GenSigStartValue\" INT 0 10000;\n"
             "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 10000;\n"
             "BA_DEF_ \"BusType\" STRING ;\n"
             "BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\",\"J1939PG\";\n"
             "BA_DEF_ BO_ \"Scale\" FLOAT -1.5E+003 1e3;\n"
             "BA_DEF_DEF_ \"GenSigStartValue\" 0;\nBA_DEF_DEF_ \"BusType\" \"CAN\";\n"
             "BA_ \"BusType\" \"CAN\";\nBA_ \"GenMsgCycleTime\" BO_ 1234 100;\n"
             "BA_ \"GenSigStartValue\" SG_ 1234 Sig1 5;\n"
             "VAL_ 1234 Sig1 1 \"One\" 0 \"Zero\" ;\n"
             "VAL_ 3221225472 Orphan 1 \"x\" ;\n"
             "SIG_GROUP_ 1234 Group1 1 : Sig1 Sig2;\n"
             "SIG_VALTYPE_ 1234 Sig1 : 0;\n"
             "SIG_VALTYPE_ 3221225472 Orphan : 0;\n");
    assert_int_equal(db->n_messages, 1); /* the independent-signal pseudo message is dropped */
    assert_int_equal(db->n_signals, 2);
    assert_string_equal(sig(db, 1234, "Sig2")->unit, "\xC2\xB0"
                                                     "C");
    static const uint8_t d[8] = {0x10, 0x32};
    assert_near(dec(db, 1234, "Sig2", d), 0x32 - 40, 0); /* Motorola 8 bits from bit 15: byte 1 */
    free(db);
}

typedef struct bad_dbc {
    const char *text;
    int rc;
    const char *msg; /* substring of the message */
} bad_dbc;

#define SG(s) " SG_ " s " (1,0) [0|0] \"\" X\n"

static void broken_files_are_rejected_with_file_line_and_expectation(void **state)
{
    (void)state;
    static const bad_dbc bad[] = {
        {"BO_ 1 M 8 X\n", -EINVAL, "t.dbc:1: expected ':' after the message name, found '8'"},
        {"\nBO_ 1 M: 8 X\n" SG("S : 60|8@1+"), -EINVAL,
         "t.dbc:3: signal S (start bit 60, 8 bits, Intel) reaches past the 8 bytes of message M"},
        {"BO_ 1 M: 2 X\n" SG("S : 3|13@0+"), -EINVAL,
         "t.dbc:2: signal S (start bit 3, 13 bits, "
         "Motorola) reaches past the 2 bytes"},
        {"BO_ 1 M: 8 X\n" SG("A : 0|8@1+") SG("B : 7|2@1+"), -EINVAL,
         "t.dbc:1: signals A and B of message M overlap"},
        {"BO_ 1 M: 8 X\n" SG("A : 7|8@0+") SG("B : 0|1@1+"), -EINVAL,
         "A and B of message M overlap"},
        {"FOO_ 1;\n", -EINVAL, "t.dbc:1: expected a DBC keyword (VERSION, NS_"},
        {"VERSION \"abc\n\n", -EINVAL, "t.dbc:1: string starting here has no closing '\"'"},
        {"BO_ 1 M: 8 X\n SG_ A : 0|8@1+ (0,0) [0|0] \"\" X\n", -EINVAL,
         "t.dbc:2: signal A has factor 0"},
        {"BO_ 1 M: 8 X\n" SG("A : 0|0@1+"), -EINVAL, "signal A has length 0"},
        {"BO_ 1 M: 8 X\n" SG("A : 0|65@1+"), -EINVAL, "the signal length in bits 65 is above 64"},
        {"BO_ 1 M: 8 X\n" SG("A : 0|8@2+"), -EINVAL, "the byte order 0 (Motorola) or 1 (Intel) 2"},
        {"BO_ 1 M: 8 X\n" SG("A : 0|8@1"), -EINVAL, "expected '+' (unsigned) or '-' (signed)"},
        {"BO_ 1 M: 8 X\n SG_ A : 0|8@1+ (1x,0) [0|0] \"\" X\n", -EINVAL,
         "expected ',' between factor and offset, found 'x'"},
        {"BO_ 1 M: 8 X\n SG_ A : 0|8@1+ (1,0) [0|0] X\n", -EINVAL,
         "t.dbc:2: expected the unit as a string \"...\", found 'X'"},
        {"BO_ 2048 M: 8 X\n", -EINVAL, "t.dbc:1: message M: 11-bit id 2048 is above 2047"},
        {"BO_ 3758096385 M: 8 X\n", -EINVAL, "id 3758096385 has bit 29 or 30 set"},
        {"BO_ 1 M: 65 X\n", -EINVAL, "the message length in bytes (0..64) 65 is above 64"},
        {"BO_ 1 M: 9 X\n", -EINVAL, "length 9 is not a CAN FD length"},
        {"BO_ 1 M: 8 X\nBO_ 1 N: 8 X\n", -EINVAL,
         "t.dbc:2: message id 1 defined twice (first on line 1)"},
        {"BO_ 1 M: 8 X\nBO_ 2 M: 8 X\n", -EINVAL, "t.dbc:2: message M defined twice"},
        {"BO_ 1 M: 8 X\n" SG("A : 0|8@1+") SG("A : 8|8@1+"), -EINVAL,
         "t.dbc:3: signal A defined twice in message M"},
        {"SG_ A : 0|8@1+ (1,0) [0|0] \"\" X\n", -EINVAL, "t.dbc:1: SG_ outside a message"},
        {"CM_ \"abc\"\n\n", -EINVAL, "t.dbc:1: CM_ statement has no terminating ';'"},
        {"BO_ 1 M: 8 X\n" SG("A : 0|16@1+") "SIG_VALTYPE_ 1 B : 1;\n", -EINVAL,
         "t.dbc:3: SIG_VALTYPE_ for signal B, which message M does not have"},
        {"BO_ 1 M: 8 X\n" SG("A : 0|16@1+") "SIG_VALTYPE_ 1 A : 1;\n", -EINVAL,
         "signal A is 16 bits; SIG_VALTYPE_ 1 needs 32"},
        {"SIG_VALTYPE_ 7 A : 1;\n", -EINVAL, "message id 7, which no BO_ defines"},
        {"BO_ 1 M: 8 X\n SG_ A : 0|8@1+ (1,0) [0|0] \"0123456789012345678901234567890123\" X\n",
         -EINVAL, "unit '012345678901234567890123...' longer than 31 characters"},
        {"BO_ 1 M: 8 X\n" SG("A m1 : 0|8@1+"), -EINVAL,
         "has multiplexed signals (m<k>) but no multiplexor"},
        {"BO_ 1 M: 8 X\n" SG("A x1 : 0|8@1+"), -EINVAL, "expected ':' or a multiplexer indicator"},
        {"BO_ 1 M: 8 X\n" SG("A : 0|8@1+") "$\n", -EINVAL, "t.dbc:3: unexpected character 0x24"},
        {"BO_ 1 M: 8\n", -EINVAL,
         "t.dbc:2: expected the sending node (or Vector__XXX), found end of file"},
    };
    bc_dbc *db = malloc(sizeof *db), *before = malloc(sizeof *db);
    assert_non_null(db);
    assert_non_null(before);
    memset(db, 0xAB, sizeof *db);
    memcpy(before, db, sizeof *db);
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char err[256] = "";
        int rc = bc_dbc_parse(bad[i].text, strlen(bad[i].text), "t.dbc", db, err, sizeof err);
        if (rc != bad[i].rc || !strstr(err, bad[i].msg))
            print_error("case %zu: rc %d, '%s', expected '%s'\n", i, rc, err, bad[i].msg);
        assert_int_equal(rc, bad[i].rc);
        assert_non_null(strstr(err, bad[i].msg));
        assert_null(strchr(err, '\n'));
        assert_memory_equal(db, before, sizeof *db); /* untouched on failure */
    }
    free(db);
    free(before);
}

static void capacities_are_errors_not_truncation(void **state)
{
    (void)state;
    static char text[65 * 32 + 70 * 48];
    size_t n = 0;
    for (int i = 0; i <= BC_DBC_MAX_MESSAGES; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, "BO_ %d M%d: 8 X\n", i + 1, i);
    bc_dbc *db = malloc(sizeof *db);
    char err[256];
    assert_int_equal(bc_dbc_parse(text, n, "t.dbc", db, err, sizeof err), -ENOSPC);
    assert_string_equal(err, "t.dbc:65: more than 64 messages (BC_DBC_MAX_MESSAGES)");
    n = (size_t)snprintf(text, sizeof text, "BO_ 1 M: 64 X\n");
    for (int i = 0; i <= BC_DBC_MAX_SIGNALS; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, SG("S%d : %d|8@1+"), i, 8 * (i % 64));
    assert_int_equal(bc_dbc_parse(text, n, "t.dbc", db, err, sizeof err), -ENOSPC);
    assert_string_equal(err, "t.dbc:66: message M has more than 64 signals (BC_DBC_MAX_SIGNALS)");
    free(db);
}

static void shipped_dbc_loads_with_the_documented_layout(void **state)
{
    (void)state;
    bc_dbc *db = malloc(sizeof *db);
    char err[256];
    int rc = bc_dbc_read(SHIPPED_DBC, db, err, sizeof err);
    if (rc)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
    assert_string_equal(db->version, "brakecurve-can/1");
    assert_int_equal(db->n_messages, 3);
    const bc_dbc_signal *s = sig(db, 0x100, "speed_mps");
    assert_int_equal(s->start_bit, 0);
    assert_int_equal(s->length_bits, 17);
    assert_near(s->factor, 0.001, 0);
    s = sig(db, 0x110, "front_position_m");
    assert_int_equal(s->length_bits, 24);
    assert_near(s->factor, 0.01, 0);
    s = sig(db, 0x120, "brake_pipe_kpa");
    assert_near(s->factor, 0.1, 0);
    assert_string_equal(s->unit, "kPa");
    assert_int_equal(bc_dbc_read(BC_SOURCE_DIR "/no/such.dbc", db, err, sizeof err), -ENOENT);
    assert_non_null(strstr(err, "no/such.dbc: cannot open"));
    free(db);
}

/* ---- project frames ----------------------------------------------------- */

static bc_dbc *shipped(bc_bcframes *b)
{
    bc_dbc *db = malloc(sizeof *db);
    char err[256];
    assert_int_equal(bc_dbc_read(SHIPPED_DBC, db, err, sizeof err), 0);
    int rc = bc_bcframes_init(b, db, err, sizeof err);
    if (rc)
        print_error("%s\n", err);
    assert_int_equal(rc, 0);
    return db;
}

static void crc8_sae_j1850_matches_published_check_values(void **state)
{
    (void)state;
    /* CRC catalogue check value, and AUTOSAR SWS CRC Library test vectors */
    assert_int_equal(bc_crc8_sae_j1850((const uint8_t *)"123456789", 9), 0x4B);
    static const uint8_t a[] = {0, 0, 0, 0}, b[] = {0xF2, 0x01, 0x83},
                         c[] = {0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF};
    assert_int_equal(bc_crc8_sae_j1850(a, sizeof a), 0x59);
    assert_int_equal(bc_crc8_sae_j1850(b, sizeof b), 0x37);
    assert_int_equal(bc_crc8_sae_j1850(c, sizeof c), 0xCB);
}

static void odometry_frame_has_the_hand_computed_bytes(void **state)
{
    (void)state;
    bc_bcframes b;
    bc_dbc *db = shipped(&b);
    bc_odometry_frame v = {27.778, -1.234, BC_FEED_VALID, 1, 0, 5}, w;
    bc_can_frame f;
    memset(&f, 0, sizeof f);
    assert_int_equal(bc_bcframes_encode_odometry(&b, &v, &f), 0);
    /* speed raw 27778 = 0x6C82 in bits 0..16; acceleration raw -1234 in 15
     * bits = 0x7B2E, << 17 = 0xF65C0000 (bytes 2, 3); direction 1 in bits
     * 34..35 = 0x04 in byte 4; counter 5 in byte 6's high nibble; the CRC
     * over 00 01 00 00 82 6C 5C F6 04 00 50 is 0xBF (bitwise Python reference) */
    static const uint8_t want[8] = {0x82, 0x6C, 0x5C, 0xF6, 0x04, 0x00, 0x50, 0xBF};
    assert_int_equal(f.can_id, 0x100);
    assert_int_equal(f.len, 8);
    assert_memory_equal(f.data, want, 8);
    assert_int_equal(bc_bcframes_decode_odometry(&b, &f, &w), 0);
    assert_near(w.speed_mps, 27.778, 1e-12);
    assert_near(w.acceleration_mps2, -1.234, 1e-12);
    assert_int_equal(w.direction, 1);
    assert_int_equal(w.counter, 5);
    free(db);
}

static void project_frames_round_trip_with_counter_and_crc(void **state)
{
    (void)state;
    bc_bcframes b;
    bc_dbc *db = shipped(&b);
    bc_can_frame f;
    memset(&f, 0, sizeof f);
    for (unsigned i = 0; i < 40; i++) {
        bc_odometry_frame o = {0.123 * i,        -0.05 * i,        (uint8_t)(i % 4),
                               (uint8_t)(i % 3), (uint8_t)(i % 2), (uint8_t)i},
                          o2;
        assert_int_equal(bc_bcframes_encode_odometry(&b, &o, &f), 0);
        assert_int_equal(bc_bcframes_kind(&b, f.can_id), BC_FRAME_ODOMETRY);
        assert_int_equal(bc_bcframes_decode_odometry(&b, &f, &o2), 0);
        assert_near(o2.speed_mps, o.speed_mps, 0.0005); /* half the 0.001 m/s resolution */
        assert_near(o2.acceleration_mps2, o.acceleration_mps2, 0.0005);
        assert_int_equal(o2.status, o.status);
        assert_int_equal(o2.direction, o.direction);
        assert_int_equal(o2.slip_slide, o.slip_slide);
        assert_int_equal(o2.counter, i % 16); /* modulo 16 */

        bc_position_frame p = {2500.0 * i + 0.37, 0.1 * i, 0.2 * i, BC_FEED_VALID, (uint8_t)i}, p2;
        assert_int_equal(bc_bcframes_encode_position(&b, &p, &f), 0);
        assert_int_equal(bc_bcframes_decode_position(&b, &f, &p2), 0);
        assert_near(p2.front_position_m, p.front_position_m, 0.005);
        assert_near(p2.confidence_over_m, p.confidence_over_m, 0.05);
        assert_near(p2.confidence_under_m, p.confidence_under_m, 0.05);
        assert_int_equal(p2.counter, i % 16);

        bc_brake_frame k = {500.0 - 3.3 * i, 12.1 * i, (uint8_t)(i > 30), BC_FEED_DEGRADED,
                            (uint8_t)i},
                       k2;
        assert_int_equal(bc_bcframes_encode_brake(&b, &k, &f), 0);
        assert_int_equal(bc_bcframes_decode_brake(&b, &f, &k2), 0);
        assert_near(k2.brake_pipe_kpa, k.brake_pipe_kpa, 0.05);
        assert_near(k2.brake_cylinder_kpa, k.brake_cylinder_kpa, 0.05);
        assert_int_equal(k2.emergency, k.emergency);
        assert_int_equal(k2.status, BC_FEED_DEGRADED);
    }
    /* 100 km at 0.01 m is within range */
    bc_position_frame p = {100000.0, 0, 0, 0, 0}, p2;
    assert_int_equal(bc_bcframes_encode_position(&b, &p, &f), 0);
    assert_int_equal(bc_bcframes_decode_position(&b, &f, &p2), 0);
    assert_near(p2.front_position_m, 100000.0, 0.005);
    free(db);
}

static void corrupt_or_masqueraded_frames_fail_the_crc(void **state)
{
    (void)state;
    bc_bcframes b;
    bc_dbc *db = shipped(&b);
    bc_brake_frame k = {498.7, 0, 0, 0, 9}, k2 = {1, 2, 3, 4, 5}, before = k2;
    bc_can_frame f, g;
    memset(&f, 0, sizeof f);
    assert_int_equal(bc_bcframes_encode_brake(&b, &k, &f), 0);
    /* CRC-8 detects every single-bit error, in data, counter and CRC alike */
    for (unsigned bit = 0; bit < 64; bit++) {
        g = f;
        g.data[bit / 8] ^= (uint8_t)(1u << (bit % 8));
        assert_int_equal(bc_bcframes_decode_brake(&b, &g, &k2), -EBADMSG);
        assert_memory_equal(&k2, &before, sizeof k2);
    }
    /* the payload of a brake frame sent under the position id */
    g = f;
    g.can_id = 0x110;
    bc_position_frame p;
    assert_int_equal(bc_bcframes_decode_position(&b, &g, &p), -EBADMSG);
    assert_int_equal(bc_bcframes_decode_odometry(&b, &f, &(bc_odometry_frame){0}), -ENOENT);
    g = f;
    g.len = 7;
    assert_int_equal(bc_bcframes_decode_brake(&b, &g, &k2), -EMSGSIZE);
    g = f;
    g.can_id |= BC_CAN_RTR_FLAG;
    assert_int_equal(bc_bcframes_decode_brake(&b, &g, &k2), -ENOENT);
    assert_int_equal(bc_bcframes_kind(&b, g.can_id), -ENOENT);
    free(db);
}

static void counter_steps_reveal_frozen_and_lost_frames(void **state)
{
    (void)state;
    bc_bcframes b;
    bc_dbc *db = shipped(&b);
    assert_int_equal(bc_bcframes_counter_step(3, 4), 1);
    assert_int_equal(bc_bcframes_counter_step(15, 0), 1);
    assert_int_equal(bc_bcframes_counter_step(3, 3), 0);
    assert_int_equal(bc_bcframes_counter_step(14, 1), 3);
    /* a frozen sender repeats its frame: the same counter twice */
    bc_odometry_frame o = {10, 0, 0, 1, 0, 7}, a, c;
    bc_can_frame f;
    memset(&f, 0, sizeof f);
    assert_int_equal(bc_bcframes_encode_odometry(&b, &o, &f), 0);
    assert_int_equal(bc_bcframes_decode_odometry(&b, &f, &a), 0);
    assert_int_equal(bc_bcframes_decode_odometry(&b, &f, &c), 0);
    assert_int_equal(bc_bcframes_counter_step(a.counter, c.counter), 0);
    free(db);
}

static void out_of_range_values_saturate_and_nan_is_refused(void **state)
{
    (void)state;
    bc_bcframes b;
    bc_dbc *db = shipped(&b);
    bc_can_frame f, before;
    memset(&f, 0, sizeof f);
    bc_odometry_frame o = {200.0, -20.0, 0, 1, 0, 1}, w;
    assert_int_equal(bc_bcframes_encode_odometry(&b, &o, &f), -ERANGE);
    assert_int_equal(bc_bcframes_decode_odometry(&b, &f, &w), 0); /* CRC still valid */
    assert_near(w.speed_mps, 131.071, 1e-9);                      /* 2^17 - 1 raw */
    assert_near(w.acceleration_mps2, -16.384, 1e-9);              /* -2^14 raw */
    before = f;
    o.speed_mps = NAN;
    assert_int_equal(bc_bcframes_encode_odometry(&b, &o, &f), -EINVAL);
    assert_memory_equal(&f, &before, sizeof f);
    free(db);
}

static void init_names_what_a_user_dbc_lacks(void **state)
{
    (void)state;
    bc_bcframes b;
    char err[256];
    bc_dbc *db = load("BO_ 256 BC_Odometry: 8 X\n" SG("speed_mps : 0|17@1+"));
    assert_int_equal(bc_bcframes_init(&b, db, err, sizeof err), -EINVAL);
    assert_string_equal(err, "DBC message BC_Odometry has no signal acceleration_mps2");
    free(db);
    db = load("BO_ 1 BC_Brake: 8 X\n");
    assert_int_equal(bc_bcframes_init(&b, db, err, sizeof err), -EINVAL);
    assert_string_equal(err, "DBC has no message BC_Odometry (sim-feeds/can/README.md)");
    free(db);
}

static void project_frames_survive_a_candump_log(void **state)
{
    (void)state;
    bc_bcframes b;
    bc_dbc *db = shipped(&b);
    bc_can_frame f, g;
    memset(&f, 0, sizeof f);
    f.t_us = INT64_C(1700000000123456);
    strcpy(f.iface, "can0");
    bc_brake_frame k = {350.2, 180.4, 1, 0, 3}, k2;
    assert_int_equal(bc_bcframes_encode_brake(&b, &k, &f), 0);
    char line[BC_CANDUMP_LINE_MAX + 1];
    assert_true(bc_candump_format_line(&f, line, sizeof line) > 0);
    assert_int_equal(bc_candump_parse_line(line, strlen(line), &g, NULL), 0);
    assert_int_equal(bc_bcframes_decode_brake(&b, &g, &k2), 0);
    assert_near(k2.brake_pipe_kpa, 350.2, 0.05);
    assert_near(k2.brake_cylinder_kpa, 180.4, 0.05);
    assert_int_equal(k2.emergency, 1);
    free(db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(intel_and_motorola_bits_follow_the_dbc_start_bit_convention),
        cmocka_unit_test(signed_values_are_twos_complement_then_scaled),
        cmocka_unit_test(sixty_four_bit_and_float_signals),
        cmocka_unit_test(cantools_motohawk_example_encodes_and_decodes),
        cmocka_unit_test(encode_then_decode_round_trips_every_layout),
        cmocka_unit_test(encode_saturates_at_the_raw_range_and_says_so),
        cmocka_unit_test(multiplexed_signals_follow_the_multiplexor),
        cmocka_unit_test(extended_multiplexing_is_parsed_and_reported_unsupported),
        cmocka_unit_test(extended_ids_have_bit_31_and_lookups_follow_linux_ids),
        cmocka_unit_test(vector_style_file_with_every_section_loads),
        cmocka_unit_test(broken_files_are_rejected_with_file_line_and_expectation),
        cmocka_unit_test(capacities_are_errors_not_truncation),
        cmocka_unit_test(shipped_dbc_loads_with_the_documented_layout),
        cmocka_unit_test(crc8_sae_j1850_matches_published_check_values),
        cmocka_unit_test(odometry_frame_has_the_hand_computed_bytes),
        cmocka_unit_test(project_frames_round_trip_with_counter_and_crc),
        cmocka_unit_test(corrupt_or_masqueraded_frames_fail_the_crc),
        cmocka_unit_test(counter_steps_reveal_frozen_and_lost_frames),
        cmocka_unit_test(out_of_range_values_saturate_and_nan_is_refused),
        cmocka_unit_test(init_names_what_a_user_dbc_lacks),
        cmocka_unit_test(project_frames_survive_a_candump_log),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
