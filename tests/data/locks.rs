//! The lock that keeps two `reproduce` processes from building the same dataset or warm-up.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;

use monodepth_repro::data::io::{build_once, lock_exclusive, lock_path};

use super::scratch;

#[test]
fn a_second_lock_of_the_same_file_waits_until_the_first_is_released() {
    let dir = scratch("lock");
    let path = lock_path(&dir.join("mini-224x64-seed2021"));
    assert_eq!(path, dir.join(".mini-224x64-seed2021.lock"));
    let first = lock_exclusive(&path, || panic!("nothing holds the lock yet")).unwrap();
    let (waiting, waited) = mpsc::channel();
    let second = {
        let path = path.clone();
        std::thread::spawn(move || {
            let _lock = lock_exclusive(&path, || waiting.send(()).unwrap()).unwrap();
        })
    };
    waited.recv().expect("the second lock is told to wait");
    assert!(!second.is_finished(), "it cannot have the lock while the first holds it");
    drop(first);
    second.join().unwrap();
    let _again = lock_exclusive(&path, || panic!("both locks were released")).unwrap();
}

#[test]
fn a_second_build_once_waits_for_the_first_build_and_then_does_not_build() {
    let dir = scratch("build-once");
    let target = &dir.join("warmup-S1");
    let builds = &AtomicUsize::new(0);
    let is_built = || target.exists();
    let build = move || {
        builds.fetch_add(1, Ordering::SeqCst);
        std::fs::create_dir_all(target).unwrap();
        Ok(())
    };
    let (building, first_is_building) = mpsc::channel();
    let (go_on, first_may_go_on) = mpsc::channel::<()>();
    let (waiting, second_waited) = mpsc::channel();
    std::thread::scope(|scope| {
        let first = scope.spawn(move || {
            let slow_build = || {
                building.send(()).unwrap();
                first_may_go_on.recv().unwrap();
                build()
            };
            build_once(target, is_built, || panic!("nothing holds the lock yet"), slow_build)
        });
        first_is_building.recv().unwrap();
        let second =
            scope.spawn(move || build_once(target, is_built, || waiting.send(()).unwrap(), build));
        second_waited.recv().expect("the second caller is told to wait");
        assert!(!second.is_finished(), "it cannot build while the first holds the lock");
        go_on.send(()).unwrap();
        first.join().unwrap().unwrap();
        second.join().unwrap().unwrap();
    });
    assert_eq!(builds.load(Ordering::SeqCst), 1, "the second found the first one's result");
    build_once(target, is_built, || panic!("no lock is held"), || panic!("it is built")).unwrap();
}
