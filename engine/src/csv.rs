//! A record's CSV rows in Rust: the bytes `python/src/hoverload/record_csv.py` writes (Python's
//! `"%.17g" % x` for a float, `"%d"` for a Boolean column's 0/1), at a fraction of its cost.
//!
//! `%.17g`: 17 significant digits, correctly rounded (Rust's `{:.16e}` gives those digits, as
//! Python's own float formatting does); with the decimal exponent X of that form, fixed notation
//! when -4 <= X < 17, else `d.ddde+XX` (at least two exponent digits); trailing zeros, and a
//! trailing point, removed. NaN is `nan` (whatever its sign), the infinities `inf` and `-inf`.

use std::fmt::Write as _;

/// Append `"%.17g" % v` (Python's) to `out`.
pub fn push_g17(v: f64, out: &mut String, scratch: &mut String) {
    if v.is_nan() {
        out.push_str("nan");
        return;
    }
    if v.is_infinite() {
        out.push_str(if v < 0.0 { "-inf" } else { "inf" });
        return;
    }
    scratch.clear();
    let _ = write!(scratch, "{:.16e}", v.abs());
    // "d.dddddddddddddddde<x>": the 17 digits are byte 0 and bytes 2..18.
    let b = scratch.as_bytes();
    let x: i32 = scratch[19..]
        .parse()
        .expect("{:e}'s exponent is an integer");
    let mut digits = [0u8; 17];
    digits[0] = b[0];
    digits[1..].copy_from_slice(&b[2..18]);
    if v.is_sign_negative() {
        out.push('-');
    }
    let trim = |d: &[u8]| d.len() - d.iter().rev().take_while(|&&c| c == b'0').count();
    let push =
        |out: &mut String, d: &[u8]| out.push_str(std::str::from_utf8(d).expect("ASCII digits"));
    if (-4..17).contains(&x) {
        if x >= 0 {
            let int = (x + 1) as usize;
            push(out, &digits[..int]);
            let frac = &digits[int..];
            let n = trim(frac);
            if n > 0 {
                out.push('.');
                push(out, &frac[..n]);
            }
        } else {
            out.push_str("0.");
            for _ in 0..(-x - 1) {
                out.push('0');
            }
            let n = trim(&digits);
            push(out, &digits[..n]);
        }
    } else {
        push(out, &digits[..1]);
        let n = trim(&digits[1..]);
        if n > 0 {
            out.push('.');
            push(out, &digits[1..1 + n]);
        }
        let _ = write!(out, "e{}{:02}", if x < 0 { '-' } else { '+' }, x.abs());
    }
}

/// The CSV rows of `columns` (each `rows` long; `ints[j]`: column j is written as `%d` of its
/// value, the Boolean columns' 0/1), one line each, `\n`-terminated.
pub fn rows(columns: &[Vec<f64>], ints: &[bool], out: &mut String) {
    let n = columns.first().map_or(0, Vec::len);
    let mut scratch = String::with_capacity(32);
    for k in 0..n {
        for (j, col) in columns.iter().enumerate() {
            if j > 0 {
                out.push(',');
            }
            if ints[j] {
                let _ = write!(out, "{}", col[k] as i64);
            } else {
                push_g17(col[k], out, &mut scratch);
            }
        }
        out.push('\n');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(v: f64) -> String {
        let (mut out, mut scratch) = (String::new(), String::new());
        push_g17(v, &mut out, &mut scratch);
        out
    }

    #[test]
    fn it_writes_what_pythons_percent_17g_writes() {
        // Python 3.11: "%.17g" % x for each x
        let cases = [
            (0.0, "0"),
            (-0.0, "-0"),
            (1.0, "1"),
            (0.1, "0.10000000000000001"),
            (5.0, "5"),
            (1e-3, "0.001"),
            (1e-4, "0.0001"),
            (1e-5, "1.0000000000000001e-05"),
            (123456.789, "123456.789"),
            (1e16, "10000000000000000"),
            (1e17, "1e+17"),
            (1.5e300, "1.5000000000000001e+300"),
            (5e-324, "4.9406564584124654e-324"),
            (-2.5e-7, "-2.4999999999999999e-07"),
            (f64::NAN, "nan"),
            (-f64::NAN, "nan"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (27.44, "27.440000000000001"),
            (9.8, "9.8000000000000007"),
        ];
        for (v, want) in cases {
            assert_eq!(g(v), want, "{v:e}");
        }
    }

    #[test]
    fn boolean_columns_are_integers() {
        let mut out = String::new();
        rows(&[vec![0.5, 1.0], vec![1.0, 0.0]], &[false, true], &mut out);
        assert_eq!(out, "0.5,1\n1,0\n");
    }
}
