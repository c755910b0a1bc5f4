//! Bad calls through the C ABI as a C program makes them.
//!
//! - Structs of a size the library does not know (a caller built against another header) are
//!   refused, never read past their end (`tests/c/struct_size.c`, with guard pages).
//! - The bad-call matrix: a C program generated from `include/ocean_nav.h` calls every export
//!   with one argument at a time made bad (NULL, NaN, ±Inf, ±1e308, huge sizes, unknown enum
//!   codes, short/zero/long `struct_size`, and every numeric field of every option struct made
//!   NaN, infinite, huge or negative), each call in its own child process with a timeout. No
//!   call may crash, abort or hang, report a panic or an internal error, or fail without a
//!   message; a non-finite number, a NULL handle and a struct of unknown size must be refused.
//! - The same C tests under AddressSanitizer/UBSan and valgrind, when those are on the machine.

mod common;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::*;

#[test]
fn short_and_long_structs_are_refused_not_read_past_their_end() {
    let exe = build_c("struct_size", &[root().join("tests/c/struct_size.c")]);
    let out = run_example(&exe);
    assert!(out.contains("0 failures"), "{out}");
    assert!(out.contains("OceanNavPlanOptions.struct_size is"), "{out}");
}

/// A parameter or struct field: its C type (normalised spacing) and name.
#[derive(Debug, Clone)]
struct Decl {
    ty: String,
    name: String,
}

#[derive(Debug)]
struct Function {
    ret: String,
    name: String,
    params: Vec<Decl>,
}

/// Drops comments and preprocessor lines, and normalises whitespace.
fn strip(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("/*") {
        out.push_str(&rest[..start]);
        rest = rest[start + 2..].split_once("*/").map_or("", |(_, r)| r);
    }
    out.push_str(rest);
    out.lines().map(|l| l.split("//").next().unwrap_or("")).filter(|l| !l.trim_start().starts_with('#')).collect::<Vec<_>>().join(" ")
}

fn decl(text: &str) -> Decl {
    let t = text.trim().replace('*', " * ");
    let words: Vec<&str> = t.split_whitespace().collect();
    let (name, ty) = words.split_last().expect("a declaration");
    let mut ty = ty.join(" ").replace(" *", "*").replace("* ", "*");
    ty = ty.replace('*', " *").trim().to_string();
    // Arrays (`char name[N]`): the name without the size, the type with `[]`.
    match name.split_once('[') {
        Some((n, _)) => Decl { ty: format!("{ty}[]"), name: n.to_string() },
        None => Decl { ty, name: name.to_string() },
    }
}

/// The header's functions and struct definitions (name → fields).
fn parse_header(header: &str) -> (Vec<Function>, BTreeMap<String, Vec<Decl>>) {
    let text = strip(header);
    let mut structs = BTreeMap::new();
    let mut rest = text.as_str();
    while let Some(at) = rest.find("typedef struct {") {
        let body_start = at + "typedef struct {".len();
        let end = rest[body_start..].find('}').expect("struct end") + body_start;
        let body = &rest[body_start..end];
        let after = &rest[end + 1..];
        let name = after.split(';').next().unwrap().trim().to_string();
        let fields = body.split(';').map(str::trim).filter(|f| !f.is_empty()).map(decl).collect();
        structs.insert(name, fields);
        rest = after;
    }
    // The C++ guard's `extern "C" {` (its `#ifdef` is dropped above) would hide the first export.
    let text = text.replace("extern \"C\" {", " ");
    let mut functions = Vec::new();
    for chunk in text.split(';') {
        let c = chunk.trim();
        let Some(open) = c.find("ocean_nav_") else { continue };
        if c.starts_with("typedef") || !c.ends_with(')') || c.contains('{') || c.contains('}') {
            continue;
        }
        let head = &c[..open];
        let Some(paren) = c[open..].find('(') else { continue };
        let name = c[open..open + paren].trim().to_string();
        if !name.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_') {
            continue;
        }
        let args = &c[open + paren + 1..c.len() - 1];
        let params = if args.trim() == "void" { vec![] } else { args.split(',').map(decl).collect() };
        functions.push(Function { ret: head.trim().to_string(), name, params });
    }
    (functions, structs)
}

const HANDLES: [(&str, &str); 4] =
    [("OceanNavField", "g_field"), ("OceanNavPlanner", "g_planner"), ("OceanNavPolicy", "g_policy"), ("OceanNavAgent", "g_agent")];

/// A plausible value of a double parameter, by name (the analytic field is 5 km square).
fn valid_double(function: &str, name: &str) -> &'static str {
    match name {
        "goal_x_m" | "goal_y_m" => "4000.0",
        "x_m" | "y_m" | "start_x_m" | "start_y_m" => "500.0",
        "lon_deg" => "-124.9",
        "lat_deg" => "44.2",
        "dt_s" => "10.0",
        "speed_mps" if function.contains("observe") => "0.0",
        "speed_mps" => "1.0",
        "turn_rate_radps" => "0.001",
        _ => "0.0",
    }
}

/// One case: C statements preparing the arguments, the call's argument list, and what the
/// result must be.
struct Case {
    label: String,
    prepare: String,
    args: Vec<String>,
    /// `Some(code)`: that status; `Some(-1)`: any non-OK status; `None`: any status.
    expect: Option<i32>,
}

struct Gen<'a> {
    structs: &'a BTreeMap<String, Vec<Decl>>,
}

impl Gen<'_> {
    fn is_versioned(&self, ty: &str) -> bool {
        self.structs.get(ty).is_some_and(|f| f.first().is_some_and(|d| d.name == "struct_size"))
    }

    /// The statements making a valid value of struct `ty` in local `var`.
    fn init_struct(&self, ty: &str, var: &str, function: &str) -> String {
        let snake: String = ty.trim_start_matches("OceanNav").chars().fold(String::new(), |mut s, c| {
            if c.is_ascii_uppercase() && !s.is_empty() {
                s.push('_');
            }
            s.push(c.to_ascii_lowercase());
            s
        });
        let mut s = format!("{ty} {var}; memset(&{var}, 0, sizeof {var});\n");
        match ty {
            "OceanNavAnalyticOptions" => writeln!(s, "ocean_nav_analytic_options_default(OCEAN_NAV_PATTERN_KIND_VORTEX, &{var});").unwrap(),
            "OceanNavState" => writeln!(s, "{var}.x_m = 500.0; {var}.y_m = 500.0;").unwrap(),
            "OceanNavObstacle" => writeln!(s, "{var}.center_x_m = 2500.0; {var}.center_y_m = 2500.0; {var}.radius_m = 100.0;").unwrap(),
            _ if ty.ends_with("Options") || ty.ends_with("Params") => {
                writeln!(s, "ocean_nav_{snake}_default(&{var});").unwrap();
            }
            _ if self.is_versioned(ty) => writeln!(s, "{var}.struct_size = sizeof {var};").unwrap(),
            _ => {}
        }
        match ty {
            "OceanNavMissionOptions" => writeln!(
                s,
                "{var}.start_x_m = 500.0; {var}.start_y_m = 500.0; {var}.goal_x_m = 4000.0; {var}.goal_y_m = 4000.0; {var}.time_limit_s = 600.0;"
            )
            .unwrap(),
            "OceanNavPlanOptions" => writeln!(s, "{var}.horizon_steps = 30; {var}.max_iterations = 20;").unwrap(),
            "OceanNavMinTravelTimeOptions" => writeln!(s, "{var}.cell_size_m = 250.0; {var}.horizon_s = 20000.0;").unwrap(),
            "OceanNavPolicyOptions" => writeln!(s, "{var}.backend = OCEAN_NAV_POLICY_BACKEND_BUILTIN;").unwrap(),
            _ => {}
        }
        let _ = function;
        s
    }

    fn cases(&self, f: &Function) -> Vec<Case> {
        let returns_status = f.ret == "OceanNavStatus";
        let mut prepare = String::new();
        let mut valid = Vec::new();
        // Per parameter: (index, variants of (label, extra statements, expression, expectation)).
        let mut variants: Vec<(usize, Vec<(String, String, String, Option<i32>)>)> = Vec::new();
        let non_ok = if returns_status { Some(-1) } else { None };
        for (i, p) in f.params.iter().enumerate() {
            let ty = p.ty.as_str();
            let base = ty.trim_start_matches("const ").trim_end_matches(" *").trim_end_matches(" *");
            let mut v: Vec<(String, String, String, Option<i32>)> = Vec::new();
            let null = |expect| ("NULL".to_string(), String::new(), "NULL".to_string(), expect);
            let handle = HANDLES.iter().find(|(t, _)| *t == base);
            if let Some((_, global)) = handle {
                if ty.ends_with("* *") {
                    writeln!(prepare, "{base} *out_{i} = NULL;").unwrap();
                    valid.push(format!("&out_{i}"));
                    v.push(null(non_ok));
                } else {
                    valid.push(global.to_string());
                    // A NULL forecast is documented as "the truth" (`ocean_nav_rollout_forecast`).
                    let may_be_null = p.name == "forecast";
                    v.push(null(if returns_status && !may_be_null { Some(1) } else { None }));
                }
            } else if ty == "const char *" {
                let good = match (f.name.as_str(), p.name.as_str()) {
                    ("ocean_nav_field_load_netcdf", _) => "\"../shared/data/ocean/WCOFS_subset.nc\"",
                    ("ocean_nav_policy_load", _) => "\"models/policy.onnx\"",
                    ("ocean_nav_struct_size", _) => "\"OceanNavPlanOptions\"",
                    // Exports write their file: into the build directory, never the source tree.
                    (name, _) if name.starts_with("ocean_nav_export_") => "\"target/bad_calls_export.out\"",
                    _ => "\"x\"",
                };
                valid.push(good.to_string());
                v.push(null(non_ok));
                v.push(("empty".into(), String::new(), "\"\"".into(), non_ok));
                v.push(("not UTF-8".into(), String::new(), "\"\\xff\\xfe.nc\"".into(), non_ok));
                v.push(("a directory".into(), String::new(), "\"/\"".into(), non_ok));
            } else if ty.ends_with(" *") && matches!(p.name.as_str(), "waypoints" | "points" | "path" | "states" | "obstacles") {
                // Arrays of structs: the big zeroed buffer (zero states lie in the domain).
                valid.push(format!("({ty})g_buffer"));
                v.push(null(None));
            } else if ty.ends_with(" *") && self.structs.contains_key(base) {
                let var = format!("s_{i}");
                prepare.push_str(&self.init_struct(base, &var, &f.name));
                valid.push(format!("&{var}"));
                // Some struct pointers may be NULL (options: the defaults; optional outputs).
                v.push(null(None));
                // `_default()` sets `struct_size` itself (it writes the whole struct, or the older
                // size a caller declared): a short buffer there is the caller's lie, not a case.
                if self.is_versioned(base) && !f.name.ends_with("_default") {
                    let refused = if returns_status { Some(2) } else { None };
                    v.push(("struct_size 0".into(), format!("{var}.struct_size = 0;"), format!("&{var}"), refused));
                    v.push((
                        "8 bytes short".into(),
                        format!("void *short_{i} = short_copy(&{var}, sizeof {var} - 8);"),
                        format!("short_{i}"),
                        refused,
                    ));
                    v.push(("8 bytes long".into(), format!("{var}.struct_size = sizeof {var} + 8;"), format!("&{var}"), refused));
                }
                if ty.starts_with("const ") {
                    for field in &self.structs[base] {
                        let fv: Vec<(&str, Option<i32>)> = match field.ty.as_str() {
                            // INFINITY is documented as "no limit" for horizons and as "frozen"
                            // for a forecast's eddy period.
                            "double" if matches!(field.name.as_str(), "horizon_s" | "eddy_period_s") => vec![
                                ("NAN", non_ok),
                                ("INFINITY", None),
                                ("-INFINITY", non_ok),
                                ("1e308", None),
                                ("-1e308", None),
                                ("-1.0", None),
                                ("0.0", None),
                            ],
                            "double" => vec![
                                ("NAN", non_ok),
                                ("INFINITY", non_ok),
                                ("-INFINITY", non_ok),
                                ("1e308", None),
                                ("-1e308", None),
                                ("-1.0", None),
                                ("0.0", None),
                            ],
                            "int32_t" if field.name != "reserved" => {
                                vec![("-1", None), ("1000", None), ("INT32_MIN", None), ("INT32_MAX", None)]
                            }
                            "uint32_t" if field.name != "struct_size" => vec![("0", None), ("UINT32_MAX", None)],
                            "uint64_t" => vec![("UINT64_MAX", None)],
                            _ => vec![],
                        };
                        // Unset NaNs of NetCDF options mean "not set": no expectation there.
                        // NetCDF options: NaN means "not set" and ±Inf an open time window;
                        // bounds are ignored unless `use_bounds` is 1.
                        let nan_means_unset = base == "OceanNavNetcdfOptions" || field.name.starts_with("bounds_");
                        for (value, expect) in fv {
                            let expect = if nan_means_unset { None } else { expect };
                            v.push((
                                format!(".{} = {value}", field.name),
                                format!("{var}.{} = {value};", field.name),
                                format!("&{var}"),
                                expect,
                            ));
                        }
                        if field.ty == "char[]" {
                            v.push((
                                format!(".{} unterminated", field.name),
                                format!("memset({var}.{}, 'a', sizeof {var}.{});", field.name, field.name),
                                format!("&{var}"),
                                non_ok,
                            ));
                        }
                        if field.ty == "const char *" {
                            v.push((
                                format!(".{} not UTF-8", field.name),
                                format!("{var}.{} = \"\\xff\";", field.name),
                                format!("&{var}"),
                                non_ok,
                            ));
                        }
                    }
                }
            } else if ty.ends_with(" *") {
                // Buffers and out-parameters of plain numbers: one big zeroed buffer.
                valid.push(format!("({ty})g_buffer"));
                v.push(null(None));
            } else if ty == "double" {
                valid.push(valid_double(&f.name, &p.name).to_string());
                for value in ["NAN", "INFINITY", "-INFINITY"] {
                    v.push((value.into(), String::new(), value.into(), non_ok));
                }
                for value in ["1e308", "-1e308"] {
                    v.push((value.into(), String::new(), value.into(), None));
                }
            } else if ty == "int32_t" {
                let good = match p.name.as_str() {
                    "kind" => "OCEAN_NAV_PATTERN_KIND_VORTEX",
                    _ => "0",
                };
                valid.push(good.into());
                for value in ["-1", "1000", "INT32_MIN", "INT32_MAX"] {
                    let expect = if f.name.contains("status_str") { None } else { non_ok };
                    v.push((value.into(), String::new(), value.into(), expect));
                }
            } else if ty == "size_t" {
                let (good, huge_ok) = match p.name.as_str() {
                    "count" => ("1", false),
                    "obstacle_count" => ("0", false),
                    _ => ("10000", true),
                };
                valid.push(good.into());
                if huge_ok {
                    // A capacity larger than the buffer: the library writes only what it needs.
                    v.push(("SIZE_MAX".into(), String::new(), "SIZE_MAX".into(), None));
                }
                v.push(("0".into(), String::new(), "0".into(), None));
                // Only an agent's batch must match its vehicle count; other counts are array lengths.
                if p.name == "count" && f.name.starts_with("ocean_nav_agent_") {
                    v.push(("2 (not the agent's)".into(), String::new(), "2".into(), non_ok));
                }
            } else if ty == "uint64_t" {
                valid.push("((uint64_t)1 << 32)".into());
                v.push(("0".into(), String::new(), "0".into(), non_ok));
                v.push(("UINT64_MAX".into(), String::new(), "UINT64_MAX".into(), None));
            } else {
                panic!("{}: parameter {} of unknown type `{ty}`: teach the bad-call matrix about it", f.name, p.name);
            }
            variants.push((i, v));
        }
        let mut cases = vec![Case { label: "valid".into(), prepare: prepare.clone(), args: valid.clone(), expect: None }];
        for (i, vs) in variants {
            for (label, extra, expr, expect) in vs {
                let mut args = valid.clone();
                args[i] = expr;
                cases.push(Case { label: format!("{} = {label}", f.params[i].name), prepare: format!("{prepare}{extra}\n"), args, expect });
            }
        }
        cases
    }
}

/// The C program: set-up of one field, planner, policy and agent, then every case in a forked
/// child with a 60 s alarm; prints one line per case.
fn matrix_program(functions: &[Function], structs: &BTreeMap<String, Vec<Decl>>) -> (String, usize) {
    let gen = Gen { structs };
    let mut body = String::new();
    let mut n = 0;
    for f in functions {
        for case in gen.cases(f) {
            let call = format!("{}({})", f.name, case.args.join(", "));
            // `ocean_nav_last_error` reports the last message; its own failures (the buffer
            // protocol) leave that message as it was.
            let run = if f.ret == "OceanNavStatus" && f.name != "ocean_nav_last_error" {
                format!("return (int)check_message({call});")
            } else {
                format!("(void){call}; return 0;")
            };
            writeln!(body, "    case {n}: {{ {}\n {run} }}", case.prepare.replace('\n', "\n      ")).unwrap();
            writeln!(body, "    /* {n}: {} {} expect {:?} */", f.name, case.label.replace("*/", "* /"), case.expect).unwrap();
            n += 1;
        }
    }
    let mut table = String::from("static const char *const LABELS[] = {\n");
    let mut expects = String::from("static const int EXPECT[] = {\n");
    for f in functions {
        for case in gen.cases(f) {
            writeln!(table, "  \"{} {}\",", f.name, case.label.replace('\\', "\\\\").replace('"', "\\\"")).unwrap();
            writeln!(expects, "  {},", case.expect.unwrap_or(-2)).unwrap();
        }
    }
    table.push_str("};\n");
    expects.push_str("};\n");
    let program = format!(
        r#"/* Generated by tests/c_bad_calls.rs from include/ocean_nav.h: the bad-call matrix. */
#define _DEFAULT_SOURCE
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include "ocean_nav.h"

static OceanNavField *g_field = NULL;
static OceanNavPlanner *g_planner = NULL;
static OceanNavPolicy *g_policy = NULL;
static OceanNavAgent *g_agent = NULL;
static unsigned char *g_buffer = NULL;
static unsigned char *g_guarded = NULL;
static size_t g_page = 0;

/* A copy of the struct at `full` declaring `declared` bytes, ending at an inaccessible page. */
static void *short_copy(const void *full, size_t declared) {{
  unsigned char *at = g_guarded + g_page - declared;
  memcpy(at, full, declared);
  uint32_t size32 = (uint32_t)declared;
  memcpy(at, &size32, sizeof size32);
  return at;
}}

/* 100 + status when a failing call left no message. */
static int check_message(OceanNavStatus status) {{
  if (status == OCEAN_NAV_STATUS_OK) return 0;
  char message[256] = {{0}};
  size_t needed = 0;
  ocean_nav_last_error(message, sizeof message, &needed);
  return needed > 1 ? (int)status : 100 + (int)status;
}}

{table}
{expects}
static int run_case(int n) {{
  switch (n) {{
{body}
    default: return 99;
  }}
}}

int main(int argc, char **argv) {{
  g_page = (size_t)sysconf(_SC_PAGESIZE);
  g_buffer = calloc(1, 16u << 20);
  g_guarded = mmap(NULL, 2 * g_page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (g_buffer == NULL || g_guarded == MAP_FAILED || mprotect(g_guarded + g_page, g_page, PROT_NONE) != 0) return 2;
  OceanNavAnalyticOptions analytic;
  ocean_nav_analytic_options_default(OCEAN_NAV_PATTERN_KIND_VORTEX, &analytic);
  OceanNavPlanOptions plan;
  ocean_nav_plan_options_default(&plan);
  plan.horizon_steps = 30;
  plan.max_iterations = 20;
  OceanNavPolicyOptions policy;
  ocean_nav_policy_options_default(&policy);
  policy.backend = OCEAN_NAV_POLICY_BACKEND_BUILTIN;
  if (ocean_nav_field_new_analytic(&analytic, NULL, 0, &g_field) != OCEAN_NAV_STATUS_OK ||
      ocean_nav_planner_new(g_field, &plan, &g_planner) != OCEAN_NAV_STATUS_OK ||
      ocean_nav_policy_load("models/policy.onnx", &policy, &g_policy) != OCEAN_NAV_STATUS_OK ||
      ocean_nav_agent_new(g_policy, NULL, &g_agent) != OCEAN_NAV_STATUS_OK) {{
    char message[512] = {{0}};
    size_t needed = 0;
    ocean_nav_last_error(message, sizeof message, &needed);
    fprintf(stderr, "set-up failed: %s\n", message);
    return 2;
  }}
  int first = argc > 1 ? atoi(argv[1]) : 0, last = argc > 2 ? atoi(argv[2]) : {n};
  int bad = 0, refused = 0;
  for (int n = first; n < last; ++n) {{
    fflush(stdout);
    pid_t child = fork();
    if (child == 0) {{
      alarm(60);
      _exit(run_case(n));
    }}
    int status = 0;
    waitpid(child, &status, 0);
    const char *verdict = "ok";
    int code = -1;
    if (WIFSIGNALED(status)) {{
      verdict = WTERMSIG(status) == SIGALRM ? "HANG" : "CRASH";
    }} else {{
      code = WEXITSTATUS(status);
      int want = EXPECT[n];
      if (code >= 100) verdict = "NO-MESSAGE";
      else if (code == OCEAN_NAV_STATUS_PANIC || code == OCEAN_NAV_STATUS_INTERNAL) verdict = "PANIC-OR-INTERNAL";
      else if (want == -1 && code == 0) verdict = "ACCEPTED";
      else if (want >= 0 && code != want) verdict = "WRONG-STATUS";
      if (code != 0) ++refused;
    }}
    if (strcmp(verdict, "ok") != 0) ++bad;
    printf("%-18s case %4d: %-60s -> %d\n", verdict, n, LABELS[n], code);
  }}
  printf("%d calls, %d refused, %d bad\n", last - first, refused, bad);
  return bad == 0 ? 0 : 1;
}}
"#
    );
    (program, n)
}

fn header_text() -> String {
    std::fs::read_to_string(root().join("include/ocean_nav.h")).expect("header")
}

fn build_matrix(name: &str, extra_flags: &[&str]) -> (PathBuf, usize) {
    let (functions, structs) = parse_header(&header_text());
    assert!(functions.len() >= 40, "parsed only {} functions", functions.len());
    let (program, n) = matrix_program(&functions, &structs);
    let dir = scratch(name);
    let src = dir.join("bad_calls.c");
    std::fs::write(&src, program).unwrap();
    let exe = dir.join("bad_calls");
    let lib_dir = library_dir();
    shared_library();
    let mut cmd = Command::new("cc");
    cmd.args(["-std=c99", "-O1", "-g", "-w"]).args(extra_flags).arg("-I").arg(root().join("include")).arg(&src).arg("-o").arg(&exe);
    cmd.arg("-L").arg(&lib_dir).arg("-locean_nav").arg(format!("-Wl,-rpath,{}", lib_dir.display())).arg("-lm");
    run_ok(&mut cmd);
    (exe, n)
}

fn run_matrix(exe: &Path, wrapper: &[&str], range: Option<(usize, usize)>) -> String {
    let mut cmd = if let Some((program, args)) = wrapper.split_first() {
        let mut c = Command::new(program);
        c.args(args).arg(exe);
        c
    } else {
        Command::new(exe)
    };
    if let Some((a, b)) = range {
        cmd.arg(a.to_string()).arg(b.to_string());
    }
    cmd.current_dir(root()).env_remove("LD_LIBRARY_PATH");
    let out = cmd.output().expect("run the bad-call matrix");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let problems: Vec<&str> = stdout.lines().filter(|l| !l.starts_with("ok ") && l.contains(" case ")).collect();
    assert!(
        out.status.success() && problems.is_empty(),
        "{} of the bad calls misbehaved:\n{}\nstderr:\n{}",
        problems.len(),
        problems.join("\n"),
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn header_parser_sees_every_export_and_struct() {
    let (functions, structs) = parse_header(&header_text());
    // Every export the header declares (a line starting with a return type and `ocean_nav_`),
    // each exactly once: the matrix covers them all.
    let header = header_text();
    let declared: std::collections::BTreeSet<&str> = header
        .lines()
        .filter_map(|l| ["OceanNavStatus ", "void ", "const char *"].iter().find_map(|r| l.strip_prefix(r)))
        .filter(|l| l.starts_with("ocean_nav_"))
        .filter_map(|l| l.split('(').next())
        .collect();
    let parsed: std::collections::BTreeSet<&str> = functions.iter().map(|f| f.name.as_str()).collect();
    assert!(functions.len() >= 40, "{} functions", functions.len());
    assert_eq!(parsed, declared, "the parser and the header disagree on the exports");
    assert_eq!(parsed.len(), functions.len(), "an export parsed twice");
    for f in &functions {
        assert!(f.ret == "OceanNavStatus" || f.ret == "void" || f.ret == "const char *", "{}: returns `{}`", f.name, f.ret);
    }
    assert!(structs["OceanNavPlanOptions"].iter().any(|d| d.name == "horizon_steps" && d.ty == "uint32_t"));
    assert_eq!(structs["OceanNavPlanOptions"][0].name, "struct_size");
}

#[test]
fn bad_call_matrix_over_every_export() {
    let (exe, n) = build_matrix("bad_calls", &[]);
    let out = run_matrix(&exe, &[], None);
    let summary = out.lines().last().unwrap_or_default();
    println!("bad-call matrix: {summary}");
    assert!(n >= 500, "only {n} cases");
    assert!(summary.ends_with(" 0 bad"), "{summary}");
}

fn have(tool: &str) -> bool {
    Command::new("sh").arg("-c").arg(format!("command -v {tool}")).output().is_ok_and(|o| o.status.success())
}

/// The C tests and the first 120 calls of the matrix built with AddressSanitizer and UBSan (the
/// library itself is Rust; this checks the C side of every call, and that nothing the library
/// hands back is misused by a correct caller).
#[test]
fn c_tests_under_address_and_undefined_sanitizers() {
    let flags = ["-fsanitize=address,undefined", "-fno-sanitize-recover=undefined", "-fno-omit-frame-pointer"];
    let probe = scratch("asan_probe").join("probe.c");
    std::fs::write(&probe, "int main(void) { return 0; }\n").unwrap();
    let ok = Command::new("cc").args(flags).arg(&probe).arg("-o").arg(probe.with_extension("")).output().is_ok_and(|o| o.status.success());
    if !ok {
        eprintln!("skipped: the C compiler cannot build with -fsanitize=address,undefined here");
        return;
    }
    let dir = scratch("asan");
    for name in ["bad_input", "struct_size"] {
        let exe = dir.join(name);
        let lib_dir = library_dir();
        shared_library();
        let mut cmd = Command::new("cc");
        cmd.args(C_FLAGS)
            .args(flags)
            .arg("-I")
            .arg(root().join("include"))
            .arg(root().join(format!("tests/c/{name}.c")))
            .arg("-o")
            .arg(&exe);
        cmd.arg("-L").arg(&lib_dir).arg("-locean_nav").arg(format!("-Wl,-rpath,{}", lib_dir.display())).arg("-lm");
        run_ok(&mut cmd);
        // The Rust library's own allocations are not instrumented; leaks of the process at exit
        // are not what this checks.
        let out = run_ok(Command::new(&exe).current_dir(root()).env("ASAN_OPTIONS", "detect_leaks=0"));
        assert!(String::from_utf8_lossy(&out.stdout).contains("0 failures"));
    }
    let (exe, _) = build_matrix("bad_calls_asan", &flags);
    let mut cmd = Command::new(&exe);
    cmd.arg("0").arg("120").current_dir(root()).env_remove("LD_LIBRARY_PATH").env("ASAN_OPTIONS", "detect_leaks=0");
    let out = cmd.output().unwrap();
    assert!(out.status.success(), "{}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
}

/// The C tests under valgrind's memcheck (when valgrind is installed: `scripts/setup.sh` lists it).
#[test]
fn c_tests_under_valgrind() {
    if !have("valgrind") {
        eprintln!("skipped: valgrind is not installed");
        return;
    }
    for name in ["bad_input", "struct_size"] {
        let exe = build_c(&format!("{name}_vg"), &[root().join(format!("tests/c/{name}.c"))]);
        let out =
            run_ok(Command::new("valgrind").args(["--error-exitcode=99", "--quiet", "--leak-check=no"]).arg(&exe).current_dir(root()));
        assert!(String::from_utf8_lossy(&out.stdout).contains("0 failures"));
    }
}

/// Damaged copies of the real ROMS file (bytes flipped in its first 64 kB, where the NetCDF and
/// HDF5 metadata live, and truncations), each loaded in its own child process: none may crash the
/// process, hang, panic or fail without a message.
#[test]
fn damaged_netcdf_files_never_crash_the_process() {
    let original = std::fs::read(root().join("../shared/data/ocean/WCOFS_subset.nc")).expect("WCOFS_subset.nc");
    let dir = scratch("damaged_files");
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut random = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut files = Vec::new();
    // More with OCEAN_NAV_DAMAGED_FILES=N (the README's figure is from N = 1000).
    let flipped: usize = std::env::var("OCEAN_NAV_DAMAGED_FILES").ok().and_then(|n| n.parse().ok()).unwrap_or(60);
    for k in 0..flipped {
        let mut bytes = original.clone();
        let flips = 1 + (random() % 16) as usize;
        for _ in 0..flips {
            let at = (random() as usize) % bytes.len().min(65_536);
            bytes[at] ^= 1 << (random() % 8);
        }
        let path = dir.join(format!("flipped_{k}.nc"));
        std::fs::write(&path, bytes).unwrap();
        files.push(path);
    }
    for k in 0..20 {
        let len = (random() as usize) % original.len();
        let path = dir.join(format!("truncated_{k}.nc"));
        std::fs::write(&path, &original[..len]).unwrap();
        files.push(path);
    }
    let exe = build_c("load_files", &[root().join("tests/c/load_files.c")]);
    let out = Command::new(&exe).args(&files).current_dir(root()).env_remove("LD_LIBRARY_PATH").output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("damaged files: {}", stdout.lines().last().unwrap_or_default());
    let problems: Vec<&str> = stdout.lines().filter(|l| !l.starts_with("ok ") && l.contains(" -> ")).collect();
    assert!(out.status.success() && problems.is_empty(), "{} damaged files misbehaved:\n{}", problems.len(), problems.join("\n"));
}
