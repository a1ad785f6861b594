//! Work in a child process: the test binary runs itself again with one test selected and
//! a job named in the environment. The child limits its own address space, so that an
//! allocation the unit should never make fails (Rust aborts on a failed allocation) in the
//! child, which the parent sees as a death by SIGABRT and reports, instead of the machine
//! swapping or the harness dying with it.
#![allow(dead_code)]

use std::process::{Command, ExitStatus};

/// The environment variable that names a child's job (absent in the parent).
pub const JOB: &str = "CRANE_TEST_JOB";
/// The address-space limit of a child: 3 GiB.
pub const ADDRESS_SPACE_BYTES: u64 = 3 << 30;

/// In a child: its job. None in the parent.
pub fn job() -> Option<String> {
    std::env::var(JOB).ok()
}

/// Limits this process's address space to `bytes` (RLIMIT_AS, soft and hard).
pub fn limit_address_space(bytes: u64) {
    let limit = libc::rlimit { rlim_cur: bytes as libc::rlim_t, rlim_max: bytes as libc::rlim_t };
    // SAFETY: setrlimit reads the one struct passed by reference.
    let r = unsafe { libc::setrlimit(libc::RLIMIT_AS, &limit) };
    assert_eq!(r, 0, "setrlimit(RLIMIT_AS, {bytes}): {}", std::io::Error::last_os_error());
}

/// What a child did.
pub struct Child {
    pub status: ExitStatus,
    pub stdout: String,
    pub stderr: String,
}

impl Child {
    /// How the child ended, in words.
    pub fn ending(&self) -> String {
        use std::os::unix::process::ExitStatusExt;
        match (self.status.code(), self.status.signal()) {
            (Some(c), _) => format!("exit code {c}"),
            (None, Some(libc::SIGABRT)) => {
                "killed by SIGABRT (an abort: a failed allocation under the address-space limit, or a \
                 panic across the C boundary)"
                    .into()
            }
            (None, Some(s)) => format!("killed by signal {s}"),
            (None, None) => "ended without a code or a signal".into(),
        }
    }

    /// The last `n` lines of the child's standard error.
    pub fn stderr_tail(&self, n: usize) -> String {
        let lines: Vec<&str> = self.stderr.lines().collect();
        lines[lines.len().saturating_sub(n)..].join("\n")
    }
}

/// Runs the test `entry` of this test binary alone in a child process with `job` (and the
/// extra environment `envs`); waits for it. Under valgrind (`--trace-children=yes`) the child
/// runs under valgrind too.
pub fn run(entry: &str, job: &str, envs: &[(&str, &str)]) -> Child {
    let exe = std::env::current_exe().expect("the test binary's path");
    let out = Command::new(exe)
        .args([entry, "--exact", "--nocapture", "--test-threads=1", "-q"])
        .env(JOB, job)
        .envs(envs.iter().copied())
        .output()
        .expect("the test binary runs again as a child");
    Child {
        status: out.status,
        stdout: String::from_utf8_lossy(&out.stdout).into(),
        stderr: String::from_utf8_lossy(&out.stderr).into(),
    }
}
