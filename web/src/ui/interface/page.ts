// Placeholder for the Interface page (owner: the interface helper replaces this file).
// It only shows what the page will hold, so that the app has a working default page meanwhile.

export function mount(host: HTMLElement): void {
  host.innerHTML = `
    <div class="placeholder">
      <h1>Interface</h1>
      <p>The robot interface (connect to a Create over WebSerial or to the emulated Create, the viewport,
      the joystick, tasks and settings) is being built.</p>
      <p>Meanwhile, try the <a href="#/spline-lab">Spline Lab</a>.</p>
    </div>`;
}
