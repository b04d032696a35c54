document.getElementById('app')!.textContent = 'emss';
